#include "report.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>

namespace exo::sim {
namespace {

constexpr double kDeg = 180.0 / M_PI;
const char* kStates[] = {"BOOT", "IDLE", "RUN", "FAULT"};

const char* state_name(int s) { return s >= 0 && s < 4 ? kStates[s] : "UNKNOWN"; }

std::string num(double v, int digits = 4) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    o += c;
  }
  return o;
}

bool in_window(const Row& row, const RunResult& r) {
  return row.state == 2 && row.knot_t_s >= 0.0 && row.knot_t_s <= r.duration_s + 1e-9;
}

}  // namespace

Rmse compute_rmse(const RunResult& r) {
  Rmse e;
  Eigen::Vector3d sq_j = Eigen::Vector3d::Zero(), sq_p = Eigen::Vector3d::Zero(), sq_e = Eigen::Vector3d::Zero();
  for (const Row& row : r.rows) {
    if (!in_window(row, r)) continue;
    sq_j += (row.q - row.q_d).cwiseAbs2();
    sq_p += (row.pose - row.pose_d).cwiseAbs2();
    sq_e += (row.q_fw - row.q).cwiseAbs2();
    ++e.samples;
  }
  if (e.samples == 0) {
    e.joint_deg.setConstant(NAN);
    e.estimate_deg.setConstant(NAN);
    e.tip_x_mm = e.tip_y_mm = e.theta_deg = NAN;
    return e;
  }
  e.joint_deg = (sq_j / e.samples).cwiseSqrt() * kDeg;
  e.estimate_deg = (sq_e / e.samples).cwiseSqrt() * kDeg;
  e.tip_x_mm = std::sqrt(sq_p[0] / e.samples) * 1e3;
  e.tip_y_mm = std::sqrt(sq_p[1] / e.samples) * 1e3;
  e.theta_deg = std::sqrt(sq_p[2] / e.samples) * kDeg;
  return e;
}

void write_telemetry_csv(const RunResult& r, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  f << "t_s,knot_t_s,state,fault,q1_deg,q2_deg,q3_deg,q1_d_deg,q2_d_deg,q3_d_deg,"
       "q1_fw_deg,q2_fw_deg,q3_fw_deg,x_mm,y_mm,theta_deg,x_d_mm,y_d_mm,theta_d_deg,"
       "p1_kpa,p2_kpa,p3_kpa,p1_fw_kpa,p2_fw_kpa,p3_fw_kpa,"
       "duty_in1,duty_in2,duty_in3,duty_ex1,duty_ex2,duty_ex3,loop_us,ref_free,t_fw_us,arrived_s\n";
  char b[1024];
  for (const Row& w : r.rows) {
    std::snprintf(b, sizeof b,
                  "%.4f,%.4f,%d,%d,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,"
                  "%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,"
                  "%u,%u,%u,%u,%u,%u,%u,%u,%u,%.4f\n",
                  w.t_s, w.knot_t_s, w.state, w.fault, w.q[0] * kDeg, w.q[1] * kDeg, w.q[2] * kDeg,
                  w.q_d[0] * kDeg, w.q_d[1] * kDeg, w.q_d[2] * kDeg, w.q_fw[0] * kDeg, w.q_fw[1] * kDeg,
                  w.q_fw[2] * kDeg, w.pose[0] * 1e3, w.pose[1] * 1e3, w.pose[2] * kDeg, w.pose_d[0] * 1e3,
                  w.pose_d[1] * 1e3, w.pose_d[2] * kDeg, w.p_pa[0] / 1e3, w.p_pa[1] / 1e3, w.p_pa[2] / 1e3,
                  w.p_fw_pa[0] / 1e3, w.p_fw_pa[1] / 1e3, w.p_fw_pa[2] / 1e3, w.duty[0], w.duty[1], w.duty[2],
                  w.duty[3], w.duty[4], w.duty[5], w.loop_us, w.ref_free, unsigned(w.t_us), w.arrived_s);
    f << b;
  }
}

void write_summary_json(const RunResult& r, const Rmse& e, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  int overruns = 0;
  for (const Row& w : r.rows) overruns += w.loop_us > r.tick_s * 1e6;
  f << "{\n";
  f << "  \"trajectory\": \"" << json_escape(r.trajectory_name) << "\",\n";
  f << "  \"law\": \"" << (r.law == 0 ? "paper" : "exact") << "\",\n";
  f << "  \"feedforward\": \"" << (r.feedforward ? "on" : "off") << "\",\n";
  f << "  \"duration_s\": " << num(r.duration_s, 3) << ",\n";
  f << "  \"lead_in_s\": " << num(r.lead_in_s, 3) << ",\n";
  f << "  \"run_start_s\": " << num(r.run_start_s, 3) << ",\n";
  f << "  \"accel_cal\": \"" << r.accel_cal << "\",\n";
  f << "  \"rmse_samples\": " << e.samples << ",\n";
  f << "  \"rmse_deg\": {\"mcp\": " << num(e.joint_deg[0]) << ", \"pip\": " << num(e.joint_deg[1])
    << ", \"dip\": " << num(e.joint_deg[2]) << "},\n";
  f << "  \"rmse_tip_mm\": {\"x\": " << num(e.tip_x_mm) << ", \"y\": " << num(e.tip_y_mm) << "},\n";
  f << "  \"rmse_theta_deg\": " << num(e.theta_deg) << ",\n";
  f << "  \"estimate_rmse_deg\": {\"mcp\": " << num(e.estimate_deg[0]) << ", \"pip\": " << num(e.estimate_deg[1])
    << ", \"dip\": " << num(e.estimate_deg[2]) << "},\n";
  f << "  \"telemetry_clock_offset_us\": " << r.clock_offset_us << ",\n";
  f << "  \"telemetry_late_ticks\": [";
  for (size_t i = 0; i < r.frames_late_by.size(); ++i) f << (i ? ", " : "") << r.frames_late_by[i];
  f << "],\n";
  f << "  \"max_pressure_kpa\": [" << num(r.max_p_pa[0] / 1e3, 2) << ", " << num(r.max_p_pa[1] / 1e3, 2)
    << ", " << num(r.max_p_pa[2] / 1e3, 2) << "],\n";
  f << "  \"realtime_factor\": " << num(r.wall_s > 0 ? r.virtual_s / r.wall_s : 0.0, 1) << ",\n";
  f << "  \"virtual_s\": " << num(r.virtual_s, 3) << ",\n";
  f << "  \"wall_s\": " << num(r.wall_s, 3) << ",\n";
  f << "  \"ticks\": " << r.ticks << ",\n";
  f << "  \"final_state\": \"" << state_name(r.final_state) << "\",\n";
  f << "  \"final_fault_code\": " << (r.rows.empty() ? 0 : r.rows.back().fault) << ",\n";
  f << "  \"faults\": [";
  for (size_t i = 0; i < r.faults.size(); ++i) {
    const FaultOutcome& o = r.faults[i];
    f << (i ? ",\n    " : "\n    ") << "{\"spec\": \"" << json_escape(o.spec.text) << "\", \"kind\": \""
      << o.spec.kind << "\", \"target\": \"" << o.spec.target << "\", \"t_s\": " << num(o.spec.t_s, 3)
      << ", \"firmware_fault_s\": " << num(o.firmware_fault_s, 3) << ", \"fault_code\": " << o.fault_code
      << ", \"vented_s\": " << num(o.vented_s, 3)
      << ", \"inflate_after_fault\": " << (o.inflate_after_fault ? "true" : "false") << "}";
  }
  f << (r.faults.empty() ? "" : "\n  ") << "],\n";
  f << "  \"loop_overruns\": " << overruns << ",\n";
  f << "  \"firmware_exit\": " << r.firmware_exit << "\n";
  f << "}\n";
}

void print_table(const RunResult& r, const Rmse& e, std::ostream& out) {
  auto row = [&](const std::string& name, double m, double p, double d, double x, double y) {
    out << std::left << std::setw(30) << name << std::right << std::fixed << std::setprecision(2);
    if (!std::isfinite(m)) {  // never in RUN on the trajectory
      out << "   n/a: no RUN sample on the trajectory (final state " << state_name(r.final_state) << ")\n";
      return;
    }
    out << std::setw(8) << m << std::setw(8) << p << std::setw(8) << d << std::setw(10) << x
        << std::setw(10) << y << "\n";
  };
  out << "\nTracking RMSE on '" << r.trajectory_name << "' (" << r.duration_s << " s, law "
      << (r.law == 0 ? "paper" : "exact") << ", feed-forward " << (r.feedforward ? "on" : "off") << ")\n";
  out << std::left << std::setw(30) << "run" << std::right << std::setw(8) << "MCP deg" << std::setw(8)
      << "PIP deg" << std::setw(8) << "DIP deg" << std::setw(10) << "tip x mm" << std::setw(10) << "tip y mm"
      << "\n";
  row("host-in-the-loop (this run)", e.joint_deg[0], e.joint_deg[1], e.joint_deg[2], e.tip_x_mm, e.tip_y_mm);
  row("paper experiment 1", 1.32, 1.46, 0.86, 1.98, 2.79);
  row("paper experiment 2", 1.63, 1.60, 0.92, 2.55, 2.71);
  out << "theta RMSE " << std::setprecision(2) << e.theta_deg << " deg; max pressure "
      << std::setprecision(1) << r.max_p_pa[0] / 1e3 << ", " << r.max_p_pa[1] / 1e3 << ", "
      << r.max_p_pa[2] / 1e3 << " kPa; final state " << state_name(r.final_state) << "; "
      << std::setprecision(0) << (r.wall_s > 0 ? r.virtual_s / r.wall_s : 0.0) << "x real time\n";
}

}  // namespace exo::sim

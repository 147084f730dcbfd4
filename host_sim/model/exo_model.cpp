// Double-precision twin of the exo-digit model; see exo_model.hpp and docs/control.md.
#include "exo_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace exo::model {
namespace {

Eigen::Vector3d vec3(const exo::Params& p, const std::string& name) {
  const std::vector<double> v = p.vec(name);
  if (v.size() != 3) throw exo::ParamError(name + ": expected 3 values");
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Eigen::Vector3d positive_vec3(const exo::Params& p, const std::string& name) {
  const Eigen::Vector3d v = vec3(p, name);
  if (!(v.array() > 0.0).all()) throw exo::ParamError(name + ": every value must be > 0");
  return v;
}

// (sin q - q cos q) / q^2 -> q/3 - q^3/30 + q^5/840 - q^7/45360
double a_form(double q, double threshold) {
  if (std::fabs(q) < threshold) {
    const double q2 = q * q;
    return q * (1.0 / 3.0 + q2 * (-1.0 / 30.0 + q2 * (1.0 / 840.0 - q2 / 45360.0)));
  }
  return (std::sin(q) - q * std::cos(q)) / (q * q);
}

// (cos q + q sin q - 1) / q^2 -> 1/2 - q^2/8 + q^4/144 - q^6/5760
double b_form(double q, double threshold) {
  if (std::fabs(q) < threshold) {
    const double q2 = q * q;
    return 0.5 + q2 * (-1.0 / 8.0 + q2 * (1.0 / 144.0 - q2 / 5760.0));
  }
  return (std::cos(q) + q * std::sin(q) - 1.0) / (q * q);
}

// (J*)^T of a chain of constant-curvature segments (lengths len, possibly 0) each followed by
// a rigid block of length 2 d whose middle takes a normal contact force: entry (i, j) is the
// virtual work of the force on block j per unit q_i (docs/control.md derives it).
Eigen::Matrix3d star_jacobian_t(const Eigen::Vector3d& len, const Eigen::Vector3d& d,
                                const Eigen::Vector3d& q, double thr) {
  double phi[4] = {0.0, q[0], q[0] + q[1], q[0] + q[1] + q[2]};  // phi[k]: angle after segment k
  Eigen::Matrix3d e = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) {
    e(i, i) = len[i] * one_minus_cos_over_sq(q[i], thr) + d[i];
    for (int j = i + 1; j < 3; ++j) {
      const double delta = phi[j + 1] - phi[i];  // q_i + ... + q_j
      double v = len[i] * (a_form(q[i], thr) * std::sin(delta) + b_form(q[i], thr) * std::cos(delta));
      v += 2.0 * d[i] * std::cos(phi[j + 1] - phi[i + 1]) + d[j];
      for (int k = i + 1; k <= j; ++k) {  // arcs of the segments between
        const double a = phi[j + 1] - phi[k + 1];
        v += len[k] * (std::cos(a) * sinc(q[k], thr) -
                       std::sin(a) * q[k] * one_minus_cos_over_sq(q[k], thr));
      }
      for (int k = i + 1; k < j; ++k) v += 2.0 * d[k] * std::cos(phi[j + 1] - phi[k + 1]);
      e(i, j) = v;
    }
  }
  return e;
}

double rational(const SoftTorqueFit& fit, double q) {
  q = std::clamp(q, fit.q_lo, fit.q_hi);
  double num = 0.0;
  for (auto it = fit.num.rbegin(); it != fit.num.rend(); ++it) num = num * q + *it;
  double den = 0.0;
  for (auto it = fit.den.rbegin(); it != fit.den.rend(); ++it) den = den * q + *it;
  return q * num / (1.0 + q * den);
}

double wrap_pi(double a) {
  while (a > M_PI) a -= 2.0 * M_PI;
  while (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

// IK with the elbow cosine clamped into [-1, 1]: a pose out of reach is projected onto the
// workspace boundary along the wrist direction. Returns true when it had to project.
bool ik_projected(const ExoModel& m, const Eigen::Vector3d& pose, Eigen::Vector3d& q) {
  const double xw = pose[0] - m.l[2] * std::cos(pose[2]);
  const double yw = pose[1] - m.l[2] * std::sin(pose[2]);
  const double a1 = 2.0 * m.l[0], a2 = 2.0 * m.l[1];
  double c2 = (xw * xw + yw * yw - a1 * a1 - a2 * a2) / (2.0 * a1 * a2);
  const bool projected = !(std::fabs(c2) <= 1.0);
  c2 = std::clamp(std::isfinite(c2) ? c2 : 1.0, -1.0, 1.0);
  const double s2 = std::sqrt(1.0 - c2 * c2);
  q[1] = std::atan2(s2, c2);
  q[0] = wrap_pi(std::atan2(yw, xw) - std::atan2(a2 * s2, a1 + a2 * c2));
  q[2] = pose[2] - q[0] - q[1];
  return projected;
}

}  // namespace

double one_minus_cos_over_sq(double q, double threshold) {
  if (std::fabs(q) < threshold) {
    const double q2 = q * q;
    return 0.5 + q2 * (-1.0 / 24.0 + q2 * (1.0 / 720.0 - q2 / 40320.0));
  }
  return (1.0 - std::cos(q)) / (q * q);
}

double sinc(double q, double threshold) {
  if (std::fabs(q) < threshold) {
    const double q2 = q * q;
    return 1.0 + q2 * (-1.0 / 6.0 + q2 * (1.0 / 120.0 - q2 / 5040.0));
  }
  return std::sin(q) / q;
}

ExoModel ExoModel::from_params(const exo::Params& p) {
  ExoModel m;
  m.l = positive_vec3(p, "finger.link_half_length_m");
  m.k_h = positive_vec3(p, "finger.joint_stiffness_nm_per_rad");
  m.q_min = vec3(p, "finger.joint_min_rad");
  m.q_max = vec3(p, "finger.joint_max_rad");
  if (!(m.q_max.array() > m.q_min.array()).all())
    throw exo::ParamError("finger.joint_max_rad must exceed finger.joint_min_rad");
  m.l_soft = positive_vec3(p, "exo.soft_length_m");
  m.d = positive_vec3(p, "exo.contact_offset_m");
  m.rp_ap = positive_vec3(p, "actuator.rp_ap_m3");
  const double margin = p.scalar("actuator.tau_fit_margin_rad");
  const char* joints[3] = {"mcp", "pip", "dip"};
  for (int i = 0; i < 3; ++i) {
    SoftTorqueFit& fit = m.tau[i];
    fit.num = p.vec(std::string("actuator.tau_num_") + joints[i]);
    fit.den = p.vec(std::string("actuator.tau_den_") + joints[i]);
    if (fit.num.empty()) throw exo::ParamError(std::string("actuator.tau_num_") + joints[i] + ": empty");
    fit.q_lo = m.q_min[i] - margin;
    fit.q_hi = m.q_max[i] + margin;
  }
  return m;
}

Eigen::Vector3d fk(const ExoModel& m, const Eigen::Vector3d& q) {
  const double p1 = q[0], p2 = q[0] + q[1], p3 = q[0] + q[1] + q[2];
  return Eigen::Vector3d(
      2.0 * m.l[0] * std::cos(p1) + 2.0 * m.l[1] * std::cos(p2) + m.l[2] * std::cos(p3),
      2.0 * m.l[0] * std::sin(p1) + 2.0 * m.l[1] * std::sin(p2) + m.l[2] * std::sin(p3), p3);
}

Eigen::Matrix3d output_jacobian(const ExoModel& m, const Eigen::Vector3d& q) {
  const double p1 = q[0], p2 = q[0] + q[1], p3 = q[0] + q[1] + q[2];
  const double sx3 = m.l[2] * std::sin(p3), cx3 = m.l[2] * std::cos(p3);
  const double sx2 = 2.0 * m.l[1] * std::sin(p2) + sx3, cx2 = 2.0 * m.l[1] * std::cos(p2) + cx3;
  const double sx1 = 2.0 * m.l[0] * std::sin(p1) + sx2, cx1 = 2.0 * m.l[0] * std::cos(p1) + cx2;
  Eigen::Matrix3d j;
  j << -sx1, -sx2, -sx3, cx1, cx2, cx3, 1.0, 1.0, 1.0;
  return j;
}

bool ik(const ExoModel& m, const Eigen::Vector3d& pose, Eigen::Vector3d& q) {
  if (!pose.allFinite()) return false;
  Eigen::Vector3d out;
  if (ik_projected(m, pose, out)) return false;
  q = out;
  return true;
}

Eigen::Vector3d soft_torque(const ExoModel& m, const Eigen::Vector3d& q) {
  return Eigen::Vector3d(rational(m.tau[0], q[0]), rational(m.tau[1], q[1]), rational(m.tau[2], q[2]));
}

Eigen::Matrix3d jh_star_t(const ExoModel& m, const Eigen::Vector3d& q) {
  return star_jacobian_t(Eigen::Vector3d::Zero(), m.l, q, m.series_threshold_rad);
}

Eigen::Matrix3d jr_star_t(const ExoModel& m, const Eigen::Vector3d& q) {
  return star_jacobian_t(m.l_soft, m.d, q, m.series_threshold_rad);
}

Eigen::Matrix3d b_r(const ExoModel& m) { return m.rp_ap.asDiagonal(); }
Eigen::Matrix3d k_h(const ExoModel& m) { return m.k_h.asDiagonal(); }

Eigen::Matrix3d coupling_matrix(const ExoModel& m, const Eigen::Vector3d& q) {
  // (J_H*)^-T K_H: the contact forces that hold the finger springs.
  const Eigen::Matrix3d forces = jh_star_t(m, q).triangularView<Eigen::Upper>().solve(k_h(m));
  return jr_star_t(m, q) * forces;
}

Eigen::Vector3d actuation_joint_torque(const ExoModel& m, const Eigen::Vector3d& q,
                                       const Eigen::Vector3d& p, const Eigen::Vector3d& tau_seg) {
  const Eigen::Vector3d seg = soft_torque(m, q) + m.rp_ap.cwiseProduct(p) + tau_seg;
  const Eigen::Vector3d force = jr_star_t(m, q).triangularView<Eigen::Upper>().solve(seg);
  return jh_star_t(m, q) * force;
}

Eigen::Vector3d balance_residual(const ExoModel& m, const Eigen::Vector3d& q,
                                 const Eigen::Vector3d& p, const Eigen::Vector3d& tau_seg) {
  return soft_torque(m, q) + m.rp_ap.cwiseProduct(p) + tau_seg - coupling_matrix(m, q) * q;
}

bool equilibrium(const ExoModel& m, const Eigen::Vector3d& p, const Eigen::Vector3d& tau_seg,
                 Eigen::Vector3d& q) {
  if (!p.allFinite() || !tau_seg.allFinite() || !q.allFinite()) return false;
  Eigen::Vector3d x = q;
  Eigen::Vector3d r = balance_residual(m, x, p, tau_seg);
  constexpr double kStep = 1e-7, kMaxStepRad = 0.25;
  for (int iter = 0; iter < 60; ++iter) {
    if (r.norm() < 1e-13) {
      q = x;
      return true;
    }
    Eigen::Matrix3d jac;
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d hi = x, lo = x;
      hi[c] += kStep;
      lo[c] -= kStep;
      jac.col(c) = (balance_residual(m, hi, p, tau_seg) - balance_residual(m, lo, p, tau_seg)) / (2 * kStep);
    }
    Eigen::Vector3d dx = jac.partialPivLu().solve(-r);
    if (!dx.allFinite()) return false;
    if (dx.cwiseAbs().maxCoeff() > kMaxStepRad) dx *= kMaxStepRad / dx.cwiseAbs().maxCoeff();
    double scale = 1.0;  // backtracking: accept the first step that lowers |r|
    Eigen::Vector3d x_new = x + dx, r_new = balance_residual(m, x_new, p, tau_seg);
    for (int k = 0; k < 20 && r_new.norm() >= r.norm(); ++k) {
      scale *= 0.5;
      x_new = x + scale * dx;
      r_new = balance_residual(m, x_new, p, tau_seg);
    }
    if (r_new.norm() >= r.norm()) {
      if (r.norm() < 1e-10) break;  // at the rounding floor
      return false;
    }
    const bool tiny = (x_new - x).norm() < 1e-14;
    x = x_new;
    r = r_new;
    if (tiny) break;
  }
  if (r.norm() > 1e-10) return false;
  q = x;
  return true;
}

Eigen::Vector3d equilibrium_pressure(const ExoModel& m, const Eigen::Vector3d& q,
                                     const Eigen::Vector3d& tau_seg) {
  return (coupling_matrix(m, q) * q - soft_torque(m, q) - tau_seg).cwiseQuotient(m.rp_ap);
}

Eigen::Vector3d f_field(const ExoModel& m, const Eigen::Vector3d& q) {
  return coupling_matrix(m, q).lu().solve(soft_torque(m, q));
}

Eigen::Matrix3d g_matrix(const ExoModel& m, const Eigen::Vector3d& q) {
  return coupling_matrix(m, q).lu().solve(b_r(m));
}

Eigen::Vector3d lf_h(const ExoModel& m, const Eigen::Vector3d& q) {
  return fk(m, q) + output_jacobian(m, q) * (f_field(m, q) - q);
}

Eigen::Matrix3d lg_h(const ExoModel& m, const Eigen::Vector3d& q) {
  return output_jacobian(m, q) * g_matrix(m, q);
}

double det_lg_h(const ExoModel& m, const Eigen::Vector3d& q) {
  const Eigen::Matrix3d e = jr_star_t(m, q);
  return 4.0 * m.l[0] * m.l[1] * std::sin(q[1]) * m.rp_ap.prod() * m.l.prod() /
         (e.diagonal().prod() * m.k_h.prod());
}

namespace {

Eigen::Vector3d pose_error(const ExoModel& m, const LawInput& in) { return fk(m, in.q) - in.y_d_now; }

// v_k + ... of Eq. 20-21 in this project's convention: z_{k+1} = (I - K_v) z_k.
Eigen::Vector3d retained_error(const LawInput& in, const Eigen::Vector3d& z) {
  return (Eigen::Vector3d::Ones() - in.kv).cwiseProduct(z);
}

Eigen::Vector3d pressures_at(const ExoModel& m, const Eigen::Vector3d& q_model,
                             const Eigen::Vector3d& q_target, const Eigen::Vector3d& tau_ff) {
  return (coupling_matrix(m, q_model) * q_target - soft_torque(m, q_model) + tau_ff).cwiseQuotient(m.rp_ap);
}

}  // namespace

LawOutput law_paper(const ExoModel& m, const LawInput& in) {
  LawOutput out;
  const Eigen::Vector3d y = fk(m, in.q);
  const Eigen::Vector3d z = y - in.y_d_now;
  const Eigen::Vector3d r = in.y_d_next + retained_error(in, z) - y;  // wanted output change
  // J dq = r with J's last row (1, 1, 1): a = dq1, b = dq1 + dq2 solve a 2x2 of det 4 l1 l2 s2.
  const Eigen::Matrix3d j = output_jacobian(m, in.q);
  const double r1 = r[0] - j(0, 2) * r[2], r2 = r[1] - j(1, 2) * r[2];
  const double m11 = j(0, 0) - j(0, 1), m12 = j(0, 1) - j(0, 2);
  const double m21 = j(1, 0) - j(1, 1), m22 = j(1, 1) - j(1, 2);
  const double det = m11 * m22 - m12 * m21;  // = 4 l1 l2 sin q2
  const double eps = 4.0 * m.l[0] * m.l[1] * kPaperDampingSin;
  out.singular = std::fabs(std::sin(in.q[1])) < kPaperDampingSin;
  const double inv = det / (det * det + (out.singular ? eps * eps : 0.0));
  const double a = (m22 * r1 - m12 * r2) * inv, b = (m11 * r2 - m21 * r1) * inv;
  const Eigen::Vector3d dq(a, b - a, r[2] - b);
  out.q_target = in.q + dq;
  out.p = pressures_at(m, in.q, out.q_target, in.tau_ff);
  return out;
}

LawOutput law_exact(const ExoModel& m, const LawInput& in) {
  LawOutput out;
  const Eigen::Vector3d target = in.y_d_next + retained_error(in, pose_error(m, in));
  out.singular = ik_projected(m, target, out.q_target);
  out.p = pressures_at(m, out.q_target, out.q_target, in.tau_ff);
  return out;
}

void set_shifted_references(const ExoModel& m, const Eigen::Vector3d& q_d_now, const Eigen::Vector3d& s_now,
                            const Eigen::Vector3d& q_d_next, const Eigen::Vector3d& s_next, LawInput& in) {
  in.y_d_now = fk(m, q_d_now + s_now);
  in.y_d_next = fk(m, q_d_next + s_next);
}

LawOutput law(const ExoModel& m, Law which, const LawInput& in) {
  return which == Law::Paper ? law_paper(m, in) : law_exact(m, in);
}

Eigen::Vector3d paper_trajectory_pose(double t) {
  // Section 5.3: x, y in mm, theta in deg, flexion negative in their frame.
  const double x_mm = ((0.002002 * t - 0.1278) * t - 1.848) * t + 99.72;
  const double y_mm = ((0.0002511 * x_mm - 0.0407) * x_mm + 2.728) * x_mm - 150.5;
  const double theta_deg = -4.0 * t - 36.0;
  return Eigen::Vector3d(x_mm * 1e-3, -y_mm * 1e-3, -theta_deg * M_PI / 180.0);
}

}  // namespace exo::model

// The coupled exo-digit / finger model of Alam et al. 2023 (seeds/001), double precision.
//
// The twin of firmware/control/ (float32): the plant of the host-in-the-loop simulator is
// built on it and the firmware is tested against it. Pinocchio style: ExoModel holds the
// constant parameters (from params/exo_digit.toml), the algorithms are free functions.
//
// Conventions (docs/control.md): q = (MCP, PIP, DIP) in rad, flexion positive; the pose
// y = h(q) = (x, y, theta) of Eq. 1-3 in m, m, rad; pressures in Pa (gauge); torques in N·m.
// Eq. 10 is written  tau_s(q) + B_R p + tau_seg = (J_R*)^T (J_H*)^-T K_H q,  where tau_seg are
// extra torques acting on the soft segments (zero in the paper; the plant's dynamics, or
// minus the RNEA feed-forward).
#pragma once

#include <Eigen/Dense>
#include <array>

#include "params.hpp"

namespace exo::model {

// tau_s,i(q) = q (a0 + a1 q + ...) / (1 + b1 q + ...), fitted over [q_lo, q_hi]
// (tools/actuator/fit_tau.py); outside that interval q is clamped for tau_s.
struct SoftTorqueFit {
  std::vector<double> num;  // a0..an
  std::vector<double> den;  // b1..bm
  double q_lo = 0.0, q_hi = 0.0;
};

struct ExoModel {
  Eigen::Vector3d l;          // finger link half-lengths l_i (Eq. 1-2), m
  Eigen::Vector3d k_h;        // finger joint stiffness K_H (Eq. 8), N·m/rad
  Eigen::Vector3d q_min, q_max;  // anatomical ranges, rad
  Eigen::Vector3d l_soft;     // soft segment lengths l^_i (Eq. 9), m
  Eigen::Vector3d d;          // segment end to contact point d_i (Eq. 9), m
  Eigen::Vector3d rp_ap;      // B_R = diag(r_p A_p) (Eq. 9), m^3
  std::array<SoftTorqueFit, 3> tau;
  // Below this |q| the 0/0 forms ((1 - cos q)/q^2, ...) use their series.
  double series_threshold_rad = 0.05;

  static ExoModel from_params(const exo::Params& params);
};

// ---- kinematics (Eq. 1-7) ------------------------------------------------------------------
Eigen::Vector3d fk(const ExoModel& m, const Eigen::Vector3d& q);  // (x, y, theta)
// dh/dq = J_H,3 of Eq. 7.
Eigen::Matrix3d output_jacobian(const ExoModel& m, const Eigen::Vector3d& q);
// Analytic inverse kinematics on the finger's branch (q2 >= 0). False (q untouched) when the
// pose is out of reach.
bool ik(const ExoModel& m, const Eigen::Vector3d& pose, Eigen::Vector3d& q);

// ---- quasi-statics (Eq. 8-11) --------------------------------------------------------------
Eigen::Vector3d soft_torque(const ExoModel& m, const Eigen::Vector3d& q);  // tau_s(q), N·m
Eigen::Matrix3d jh_star_t(const ExoModel& m, const Eigen::Vector3d& q);   // (J_H*)^T
Eigen::Matrix3d jr_star_t(const ExoModel& m, const Eigen::Vector3d& q);   // (J_R*)^T
Eigen::Matrix3d b_r(const ExoModel& m);
Eigen::Matrix3d k_h(const ExoModel& m);
// M(q) = (J_R*)^T (J_H*)^-T K_H, the matrix of Eq. 10, 13, 14.
Eigen::Matrix3d coupling_matrix(const ExoModel& m, const Eigen::Vector3d& q);
// Finger joint torques the exo produces: J_H*^T J_R*^-T (tau_s(q) + B_R p + tau_seg).
// K_H q = actuation_joint_torque(...) is exactly Eq. 10.
Eigen::Vector3d actuation_joint_torque(const ExoModel& m, const Eigen::Vector3d& q,
                                       const Eigen::Vector3d& p, const Eigen::Vector3d& tau_seg);
// Eq. 10 left side: tau_s(q) + B_R p + tau_seg - M(q) q (zero at equilibrium), N·m.
Eigen::Vector3d balance_residual(const ExoModel& m, const Eigen::Vector3d& q,
                                 const Eigen::Vector3d& p, const Eigen::Vector3d& tau_seg);
// Newton on Eq. 10 from the guess in q. False (q untouched) when it does not converge.
bool equilibrium(const ExoModel& m, const Eigen::Vector3d& p, const Eigen::Vector3d& tau_seg,
                 Eigen::Vector3d& q);
// Pressures that hold q in equilibrium (Eq. 10 solved for p).
Eigen::Vector3d equilibrium_pressure(const ExoModel& m, const Eigen::Vector3d& q,
                                     const Eigen::Vector3d& tau_seg);

// ---- state-space form and Lie derivatives (Eq. 12-18) -------------------------------------
Eigen::Vector3d f_field(const ExoModel& m, const Eigen::Vector3d& q);  // Eq. 13
Eigen::Matrix3d g_matrix(const ExoModel& m, const Eigen::Vector3d& q);  // Eq. 14
// First-order output prediction y_{k+1} = L_f h + L_G h p (docs/control.md: about x_k,
// L_f h = h(x_k) + J (f(x_k) - x_k), L_G h = J G).
Eigen::Vector3d lf_h(const ExoModel& m, const Eigen::Vector3d& q);
Eigen::Matrix3d lg_h(const ExoModel& m, const Eigen::Vector3d& q);
// det L_G h in closed form: 4 l1 l2 sin q2 prod(r_p A_p) prod(l) / (prod(e_ii) prod(k_h)).
double det_lg_h(const ExoModel& m, const Eigen::Vector3d& q);

// ---- control laws (twins of firmware/control/law.c) ----------------------------------------
enum class Law { Paper = 0, Exact = 1 };

struct LawInput {
  Eigen::Vector3d q;                  // measured joint angles
  // desired pose at k and k+1; with the integral's shift, set_shifted_references
  Eigen::Vector3d y_d_now, y_d_next;
  // Fraction of the output error removed per step: z_{k+1} = (I - K_v) z_k, 0 < kv <= 1
  // (the paper's v = -K_v' z with K_v' = K_v - I; docs/control.md says why).
  Eigen::Vector3d kv = Eigen::Vector3d::Constant(0.5);
  Eigen::Vector3d tau_ff = Eigen::Vector3d::Zero();  // torque the segments must add, N·m
};

struct LawOutput {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();       // unclamped pressures, Pa
  Eigen::Vector3d q_target = Eigen::Vector3d::Zero();  // x*_{k+1}
  bool singular = false;  // paper: damped near q2 = 0; exact: target projected into reach
};

// Damping of the paper law's inverse near q2 = 0: 1/D -> D / (D^2 + eps^2), D = 4 l1 l2 sin q2.
constexpr double kPaperDampingSin = 0.02;  // eps = 4 l1 l2 * this

// Paper, Eq. 19-21: x* = x_k + J^-1 (y_d_next + (I - K_v) z - h(x_k)), h linearised about x_k, f and G at x_k.
LawOutput law_paper(const ExoModel& m, const LawInput& in);
// Exact discrete inversion: x* = IK(y_d_next + (I - K_v) z), p from Eq. 10 at x*.
LawOutput law_exact(const ExoModel& m, const LawInput& in);
LawOutput law(const ExoModel& m, Law which, const LawInput& in);
// The desired poses of a step with the integral action (firmware/control/integral.h), which
// shifts each knot by s: y_d_next = h(q_d_next + s_next), and the error z_k measured against
// the pose the previous step aimed at, y_d_now = h(q_d_now + s_now) with s_now the shift
// before this step's update (docs/control.md, "The shifted reference"). Zero shifts give the
// unshifted references.
void set_shifted_references(const ExoModel& m, const Eigen::Vector3d& q_d_now, const Eigen::Vector3d& s_now,
                            const Eigen::Vector3d& q_d_next, const Eigen::Vector3d& s_next, LawInput& in);

// The desired fingertip pose of the paper's Section 5.3 experiment at time t, in this model's
// flexion-positive frame (y and theta mirrored), m and rad.
Eigen::Vector3d paper_trajectory_pose(double t_s);

// Series-safe helpers (exposed for the tests).
double one_minus_cos_over_sq(double q, double threshold);  // (1 - cos q)/q^2
double sinc(double q, double threshold);                     // sin q / q

}  // namespace exo::model

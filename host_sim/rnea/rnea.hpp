// Inverse dynamics tau = ID(q, v, a) of a serial chain: the algorithms as free functions on a
// constant Model and a per-call Data (Pinocchio style). Every algorithm gives the same torques
// (to rounding); they differ in how the work is spread:
//   serial  Algorithm 1 (seeds/000), one knot at a time, knots split across threads
//   scan    Algorithm 2: each knot's chain solved by Kogge-Stone recursive doubling on threads
//   batch   Algorithm 1 over many knots at once: threads x SIMD lanes (8 knots per instruction)
//   planar  the parallel-axis fast path (detected: Model::is_planar()), SIMD across knots
// Knot matrices are n x pt (one column per knot, Eigen's column-major), tau likewise.
#pragma once

#include <Eigen/Dense>
#include <string>

#include "model.hpp"
#include "planar_kernel.hpp"
#include "serial_kernel.hpp"
#include "serial_soa.hpp"

namespace exo::rnea {

struct Data {
  explicit Data(const Model& model);
  SerialScratch<double> serial;
  SoaScratch soa;
  PlanarScratch<double> planar;
  Eigen::VectorXd tau;
};

// One knot, Algorithm 1. Returns data.tau.
const Eigen::VectorXd& rnea(const Model& model, Data& data, const Eigen::VectorXd& q,
                            const Eigen::VectorXd& v, const Eigen::VectorXd& a);
// One knot on the planar fast path; throws ModelError if the model is not planar.
const Eigen::VectorXd& rnea_planar(const Model& model, Data& data, const Eigen::VectorXd& q,
                                   const Eigen::VectorXd& v, const Eigen::VectorXd& a);

enum class Algo { Serial, Scan, Batch, Planar };
Algo algo_from_name(const std::string& name);  // "serial" | "scan" | "batch" | "planar"
const char* algo_name(Algo algo);

// Many knots. Tau is resized to n x pt. threads >= 1. Throws ModelError on shape mismatch
// (and for Planar on a non-planar model).
void rnea_knots(const Model& model, Algo algo, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& V,
                const Eigen::MatrixXd& A, Eigen::MatrixXd& Tau, int threads = 1);

// The pieces rnea_knots dispatches to (columns [first, last) of the knot matrices).
void rnea_serial_range(const Model& model, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& V,
                       const Eigen::MatrixXd& A, Eigen::MatrixXd& Tau, int first, int last);
void rnea_batch_range(const Model& model, bool planar, const Eigen::MatrixXd& Q,
                      const Eigen::MatrixXd& V, const Eigen::MatrixXd& A, Eigen::MatrixXd& Tau,
                      int first, int last);
void rnea_scan(const Model& model, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& V,
               const Eigen::MatrixXd& A, Eigen::MatrixXd& Tau, int threads);

}  // namespace exo::rnea

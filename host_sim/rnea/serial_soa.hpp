// Algorithm 1 for one knot laid out for SIMD across joints (structure of arrays): the work
// that does not depend on the parent (joint rotations with their sin/cos, body forces) runs as
// loops over all joints that the compiler vectorises; only the two recurrences stay serial.
// Same equations as serial_kernel.hpp (which the batch path runs across knots instead).
#pragma once

#include <vector>

#include "model.hpp"

namespace exo::rnea {

// The model's moving joints as arrays (built once from Model::kernel()).
struct SoaChain {
  int n = 0;
  std::vector<double> A[9], B[9], C[9];  // R(q) = cos q A + B + sin q C (prismatic: B = R_tree)
  std::vector<double> p[3], axis[3], axis_p[3], slides;  // slides: 1 prismatic, 0 revolute
  std::vector<double> mass, h[3], I[6];                  // I: xx xy xz yy yz zz about the origin
  std::vector<unsigned char> revolute;
  explicit SoaChain(const Model& model);
};

struct SoaScratch {
  std::vector<double> s, c, R[9], pos[3], v[6], a[6], f[6];
  void resize(int n);
};

void rnea_soa_kernel(const SoaChain& chain, const Eigen::Vector3d& gravity, SoaScratch& ws, const double* q,
                     const double* qd, const double* qdd, double* tau);

}  // namespace exo::rnea

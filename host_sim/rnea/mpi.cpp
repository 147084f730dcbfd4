#include "mpi.hpp"

#include <vector>

namespace exo::rnea::mpi {

void rnea_knots_mpi(const Model& model, Algo local, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& V,
                    const Eigen::MatrixXd& A, Eigen::MatrixXd& Tau, int threads, MPI_Comm comm) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const int n = model.nv();
  const int pt = static_cast<int>(Q.cols());
  auto first = [&](int r) { return static_cast<int>(int64_t(pt) * r / size); };
  const int lo = first(rank), count = first(rank + 1) - lo;
  Eigen::MatrixXd mine;
  rnea_knots(model, local, Q.middleCols(lo, count), V.middleCols(lo, count), A.middleCols(lo, count),
             mine, threads);
  std::vector<int> counts(size), displs(size);
  for (int r = 0; r < size; ++r) {
    counts[r] = (first(r + 1) - first(r)) * n;
    displs[r] = first(r) * n;
  }
  if (rank == 0) Tau.resize(n, pt); else Tau.resize(0, 0);
  MPI_Gatherv(mine.data(), count * n, MPI_DOUBLE, rank == 0 ? Tau.data() : nullptr, counts.data(),
              displs.data(), MPI_DOUBLE, 0, comm);
}

}  // namespace exo::rnea::mpi

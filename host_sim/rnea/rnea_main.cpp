// build/host/rnea: inverse dynamics of knots from a CSV file (see cli_args.cpp usage()).
#include <iostream>

#include "cli_args.hpp"
#include "knots_csv.hpp"
#include "params.hpp"
#include "rnea.hpp"
#include "urdf.hpp"
#ifdef EXO_RNEA_HAVE_MPI
#include "mpi.hpp"
#endif

namespace {

using namespace exo::rnea;

void compute(const CliOptions& o, bool write) {
  const Model model = build_model(o);
  const Knots k = read_knots_file(o.in, model.nv());
  Eigen::MatrixXd tau;
#ifdef EXO_RNEA_HAVE_MPI
  if (o.algo == "mpi") {
    const Algo local = model.is_planar() ? Algo::Planar : Algo::Batch;
    mpi::rnea_knots_mpi(model, local, k.Q, k.V, k.A, tau, o.threads, MPI_COMM_WORLD);
  } else
#endif
    rnea_knots(model, algo_from_name(o.algo), k.Q, k.V, k.A, tau, o.threads);
  if (write) write_csv_file(o.out, numbered("tau", model.nv()), tau.transpose());
}

int report(const std::exception& e, bool usage_error) {
  std::cerr << "rnea: error: " << e.what() << "\n";
  if (usage_error) std::cerr << usage();
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  CliOptions o;
  try {
    o = parse_cli(argc, argv);
  } catch (const std::exception& e) {
    return report(e, true);
  }
  if (o.help) {
    std::cout << usage();
    return 0;
  }
  if (o.algo == "mpi") {
#ifdef EXO_RNEA_HAVE_MPI
    MPI_Init(&argc, &argv);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    int rc = 0;
    try {
      compute(o, rank == 0);
    } catch (const std::exception& e) {
      rc = rank == 0 ? report(e, false) : 2;
    }
    MPI_Finalize();
    return rc;
#else
    return report(UsageError("this build has no MPI (mpich not found at configure time)"), false);
#endif
  }
  try {
    compute(o, true);
  } catch (const std::exception& e) {
    return report(e, false);
  }
  return 0;
}

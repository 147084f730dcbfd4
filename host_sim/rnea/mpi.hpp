// Knots distributed across MPI ranks (mpich): rank r computes the contiguous columns
// [r*pt/size, (r+1)*pt/size) with `local` on `threads` threads, rank 0 gathers tau. Every rank
// must hold the same model and knots (the CLI has each rank read the same files).
#pragma once

#include <mpi.h>

#include "rnea.hpp"

namespace exo::rnea::mpi {

// Tau is filled on rank 0 only (n x pt); other ranks get it empty.
void rnea_knots_mpi(const Model& model, Algo local, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& V,
                    const Eigen::MatrixXd& A, Eigen::MatrixXd& Tau, int threads, MPI_Comm comm);

}  // namespace exo::rnea::mpi

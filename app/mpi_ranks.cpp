#include "mpi_ranks.hpp"

#define OMPI_SKIP_MPICXX 1  // the C API only: no OpenMPI C++ bindings to link
#include <mpi.h>

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <stdexcept>

namespace dt::cli {

Ranks::Ranks(int* argc, char*** argv) {
  // Only under a launcher: a lone process should not need the MPI runtime's daemons.
  if (!std::getenv("OMPI_COMM_WORLD_SIZE") && !std::getenv("PMIX_RANK")) return;
  MPI_Init(argc, argv);
  mpi_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

Ranks::~Ranks() {
  if (mpi_) MPI_Finalize();
}

void Ranks::barrier() const {
  if (mpi_) MPI_Barrier(MPI_COMM_WORLD);
}

void Ranks::sum(double* values, std::size_t count) const {
  if (!mpi_) return;
  // In chunks that fit MPI's int count.
  for (std::size_t at = 0; at < count;) {
    const int n = static_cast<int>(std::min<std::size_t>(count - at, INT_MAX));
    if (MPI_Allreduce(MPI_IN_PLACE, values + at, n, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD) != MPI_SUCCESS)
      throw std::runtime_error("MPI_Allreduce failed");
    at += static_cast<std::size_t>(n);
  }
}

bool Ranks::all(bool mine) const {
  if (!mpi_) return mine;
  int in = mine ? 1 : 0, out = 0;
  MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
  return out != 0;
}

double Ranks::max(double mine) const {
  if (!mpi_) return mine;
  double out = 0;
  MPI_Allreduce(&mine, &out, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return out;
}

}  // namespace dt::cli

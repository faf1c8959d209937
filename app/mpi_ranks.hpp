// The ranks of an MPI job (OpenMPI). Started by mpirun, the binary is one of several ranks;
// started alone, it is rank 0 of 1 and MPI is not initialised at all.
#pragma once

#include "core/common/collective.hpp"

namespace dt::cli {

class Ranks : public Collective {
 public:
  Ranks(int* argc, char*** argv);
  ~Ranks() override;
  Ranks(const Ranks&) = delete;
  Ranks& operator=(const Ranks&) = delete;
  unsigned rank() const override { return static_cast<unsigned>(rank_); }
  unsigned ranks() const override { return static_cast<unsigned>(size_); }
  int size() const { return size_; }
  void sum(double* values, std::size_t count) const override;
  void barrier() const override;
  // True when every rank passes true (a rank that failed its tasks passes false).
  bool all(bool mine) const;
  double max(double mine) const;  // the largest value over the ranks

 private:
  bool mpi_ = false;
  int rank_ = 0, size_ = 1;
};

}  // namespace dt::cli

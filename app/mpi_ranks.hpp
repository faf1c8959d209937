// The ranks of an MPI job (OpenMPI). Started by mpirun, the binary is one of several ranks;
// started alone, it is rank 0 of 1 and MPI is not initialised at all.
#pragma once

namespace dt::cli {

class Ranks {
 public:
  Ranks(int* argc, char*** argv);
  ~Ranks();
  Ranks(const Ranks&) = delete;
  Ranks& operator=(const Ranks&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  void barrier() const;
  // True when every rank passes true (a rank that failed its tasks passes false).
  bool all(bool mine) const;
  double max(double mine) const;  // the largest value over the ranks

 private:
  bool mpi_ = false;
  int rank_ = 0, size_ = 1;
};

}  // namespace dt::cli

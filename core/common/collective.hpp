// The processes of one job that train and mine as one: MPI ranks under mpirun. The app provides
// the implementation (core links no MPI); a null Collective* means a process alone.
#pragma once

#include <cstddef>

namespace dt {

class Collective {
 public:
  virtual ~Collective() = default;
  virtual unsigned rank() const = 0;
  virtual unsigned ranks() const = 0;
  // values[0 .. count) := their element-wise sums over the ranks; every rank makes the same calls.
  virtual void sum(double* values, std::size_t count) const = 0;
  virtual void barrier() const = 0;
};

inline unsigned rank_of(const Collective* c) { return c ? c->rank() : 0u; }
inline unsigned ranks_of(const Collective* c) { return c ? c->ranks() : 1u; }
inline void sum_over(const Collective* c, double* values, std::size_t count) {
  if (c && c->ranks() > 1) c->sum(values, count);
}
inline void barrier_of(const Collective* c) {
  if (c && c->ranks() > 1) c->barrier();
}

}  // namespace dt

// Header-only, for testing a learner with capability `collective` without MPI: R ranks in one
// process, one thread each, joined by the element-wise sum a host makes with MPI_Allreduce
// (added in rank order, as MPI's reduction of R ranks is for R = 2) and a barrier.
//
//   dt::sdk::testing::ThreadRanks group(2);
//   spec.collective = &group.collective(r);   // rank r's dt_learner_spec, on rank r's thread
#ifndef DEXTRACK_TESTING_THREAD_RANKS_HPP
#define DEXTRACK_TESTING_THREAD_RANKS_HPP

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <vector>

#include "../dt_learner.h"

namespace dt::sdk::testing {

class ThreadRanks {
 public:
  explicit ThreadRanks(unsigned ranks) : slots_(ranks), members_(ranks) {
    for (unsigned r = 0; r < ranks; ++r) {
      members_[r].group = this;
      dt_collective& c = members_[r].collective;
      c.struct_size = sizeof(dt_collective);
      c.struct_version = DT_COLLECTIVE_VERSION;
      c.rank = r;
      c.ranks = ranks;
      c.context = &members_[r];
      c.sum = [](void* context, double* values, uint64_t count) -> int32_t {
        Member* m = static_cast<Member*>(context);
        m->group->sum(m->collective.rank, values, static_cast<std::size_t>(count));
        return DT_OK;  // ABI 1.9's convention; ThreadRanks serves plugins built with this SDK
      };
    }
  }
  ThreadRanks(const ThreadRanks&) = delete;
  ThreadRanks& operator=(const ThreadRanks&) = delete;

  unsigned ranks() const { return static_cast<unsigned>(slots_.size()); }

  // Every rank calls it with the same count; each gets the sum of all ranks' values.
  void sum(unsigned rank, double* values, std::size_t count) {
    slots_[rank].assign(values, values + count);
    barrier();
    for (std::size_t i = 0; i < count; ++i) {
      double total = slots_[0][i];
      for (std::size_t r = 1; r < slots_.size(); ++r) total += slots_[r][i];
      values[i] = total;
    }
    barrier();  // no rank overwrites its slot before every rank has read
  }

  void barrier() {
    std::unique_lock<std::mutex> lock(mutex_);
    const unsigned generation = generation_;
    if (++arrived_ == slots_.size()) {
      arrived_ = 0;
      ++generation_;
      woken_.notify_all();
    } else {
      woken_.wait(lock, [&] { return generation_ != generation; });
    }
  }

  // Rank r's C view, valid as long as the group.
  const dt_collective& collective(unsigned rank) const { return members_[rank].collective; }

 private:
  struct Member {
    ThreadRanks* group = nullptr;
    dt_collective collective{};
  };
  std::mutex mutex_;
  std::condition_variable woken_;
  unsigned arrived_ = 0, generation_ = 0;
  std::vector<std::vector<double>> slots_;
  std::vector<Member> members_;
};

}  // namespace dt::sdk::testing

#endif

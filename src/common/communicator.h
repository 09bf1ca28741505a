// The processes of one run and what they exchange (docs/distributed.md). Training splits its
// environments over the processes ("ranks") and gathers every rollout to all of them, so each
// runs the same update on the same numbers; with --update-shards each computes part of every
// minibatch's gradient and owns a slice of the parameters (rl/sharded_step.h), exchanged by an
// alltoall and an in-place allgather. A run in one process uses SingleProcess; `mpirun -np P
// gridrl train` an MPI communicator (src/dist).
#pragma once

#include <cstddef>
#include <cstring>

namespace gridrl {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;  // this process, 0 .. size() - 1
  virtual int size() const = 0;  // processes in the run
  // Every rank gives `count` values; every rank receives size() x count of them, rank r's at
  // [r count, (r + 1) count). Collective: all ranks call it with the same count.
  virtual void allgather(const float* local, size_t count, float* all) const = 0;
  virtual void allgather(const double* local, size_t count, double* all) const = 0;
  // allgather with each rank's values already in place, at [rank() count, (rank() + 1) count).
  virtual void allgather_in_place(float* all, size_t count) const = 0;
  // Every rank gives size() blocks of `count` values, block q for rank q; every rank receives
  // size() blocks, rank p's at [p count, (p + 1) count). Collective, the same count on all.
  virtual void alltoall(const float* blocks, size_t count, float* received) const = 0;
};

// A run in one process: rank 0 of 1, a gather is a copy.
class SingleProcess final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void allgather(const float* local, size_t count, float* all) const override {
    if (count > 0) std::memmove(all, local, count * sizeof(float));
  }
  void allgather(const double* local, size_t count, double* all) const override {
    if (count > 0) std::memmove(all, local, count * sizeof(double));
  }
  void allgather_in_place(float*, size_t) const override {}
  void alltoall(const float* blocks, size_t count, float* received) const override {
    if (count > 0) std::memmove(received, blocks, count * sizeof(float));
  }
};

// The one SingleProcess (a default for code that may run distributed).
inline const Communicator& single_process() {
  static const SingleProcess one;
  return one;
}

}  // namespace gridrl

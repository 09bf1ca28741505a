#include "dist/world.h"

#include <climits>
#include <cstdlib>
#include <memory>
#include <string>

#include "common/error.h"

#if GRIDRL_MPI
#include <mpi.h>
#endif

namespace gridrl::dist {
namespace {

constexpr int kUnknownSize = -1;

// The number of processes a launcher started, from its environment (0: not launched by one;
// kUnknownSize: launched, size not exported): Open MPI's mpirun, PMIx (srun --mpi=pmix), PMI
// (srun --mpi=pmi2, MPICH's mpiexec).
int launched_processes() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"}) {
    if (const char* v = std::getenv(name)) return std::atoi(v);
  }
  // PMIx does not always export a size; its rank says a launcher is there.
  if (std::getenv("PMIX_RANK") != nullptr) return kUnknownSize;
  return 0;
}

#if GRIDRL_MPI

int checked_count(size_t count) {
  if (count > static_cast<size_t>(INT_MAX)) {
    throw Error("a gather of " + std::to_string(count) +
                " values per rank is larger than MPI's int count; use fewer steps per update");
  }
  return static_cast<int>(count);
}

class MpiWorld final : public Communicator {
 public:
  MpiWorld() {
    int provided = 0;
    // Only the thread that calls world() talks to MPI; the environments' threads never do.
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiWorld() override {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void allgather(const float* local, size_t count, float* all) const override {
    const int n = checked_count(count);
    MPI_Allgather(local, n, MPI_FLOAT, all, n, MPI_FLOAT, MPI_COMM_WORLD);
  }
  void allgather(const double* local, size_t count, double* all) const override {
    const int n = checked_count(count);
    MPI_Allgather(local, n, MPI_DOUBLE, all, n, MPI_DOUBLE, MPI_COMM_WORLD);
  }
  void allgather_in_place(float* all, size_t count) const override {
    const int n = checked_count(count);
    MPI_Allgather(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, all, n, MPI_FLOAT, MPI_COMM_WORLD);
  }
  void alltoall(const float* blocks, size_t count, float* received) const override {
    const int n = checked_count(count);
    MPI_Alltoall(blocks, n, MPI_FLOAT, received, n, MPI_FLOAT, MPI_COMM_WORLD);
  }

 private:
  int rank_ = 0, size_ = 1;
};

std::unique_ptr<MpiWorld>& mpi_world() {
  static std::unique_ptr<MpiWorld> world;  // finalized at exit
  return world;
}

#endif

}  // namespace

bool built_with_mpi() { return GRIDRL_MPI != 0; }

const Communicator& world() {
  const int launched = launched_processes();
  if (launched == 0) return single_process();
#if GRIDRL_MPI
  std::unique_ptr<MpiWorld>& w = mpi_world();
  if (!w) w = std::make_unique<MpiWorld>();
  return *w;
#else
  if (launched == 1) return single_process();
  const std::string count = launched == kUnknownSize ? "several" : std::to_string(launched);
  throw Error("started as one of " + count +
              " processes by an MPI launcher, but this gridrl was built without MPI: each " +
              "process would train alone and all would write the same files. Build with " +
              "-DGRIDRL_MPI=ON (Debian libopenmpi-dev; scripts/setup does it when installed)");
#endif
}

void abort_run_if_distributed(int exit_code) {
#if GRIDRL_MPI
  const std::unique_ptr<MpiWorld>& w = mpi_world();
  if (w && w->size() > 1) MPI_Abort(MPI_COMM_WORLD, exit_code);
#else
  (void)exit_code;
#endif
}

}  // namespace gridrl::dist

// The single-process communicator, the choice of world (MPI only when launched as a rank) and the process's world.
#include "ppo/communicator.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>

namespace gridppo::ppo {

#if defined(GRIDPPO_MPI)
// ppo/mpi_communicator.cc.
std::unique_ptr<Communicator> MakeMpiCommunicator(int* argc, char*** argv);
void FinalizeMpi();
#endif

namespace {

class SingleProcessCommunicator final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  std::string Describe() const override { return "single process"; }
  void AllreduceSum(std::span<double>) override {}
  void AllreduceSum(std::span<float>) override {}
  void AllreduceSum(std::span<int64_t>) override {}
  void Allgather(std::span<const double> mine, std::span<double> all) override {
    std::copy(mine.begin(), mine.end(), all.begin());
  }
  void GatherToRoot(std::span<const unsigned char> mine, std::vector<unsigned char>& all) override {
    all.assign(mine.begin(), mine.end());
  }
  void Broadcast(std::vector<unsigned char>&) override {}
  bool WaitForAll(const std::function<bool()>&, double) override { return true; }
  [[noreturn]] void Abort(int code) override {
    std::fflush(nullptr);
    std::exit(code);
  }
};

Communicator* g_world = nullptr;

}  // namespace

Communicator* SeveralRanks(Communicator* comm) { return comm != nullptr && comm->size() > 1 ? comm : nullptr; }

std::string BroadcastString(Communicator& comm, const std::string& text) {
  std::vector<unsigned char> bytes(text.begin(), text.end());
  comm.Broadcast(bytes);
  return {bytes.begin(), bytes.end()};
}

void OnRoot(Communicator& comm, const std::function<void()>& work) {
  std::string error;
  std::exception_ptr failure;
  if (comm.root()) {
    try {
      work();
    } catch (const std::exception& e) {
      error = *e.what() != '\0' ? e.what() : "failed";
      failure = std::current_exception();
    }
  }
  if (comm.size() > 1) error = BroadcastString(comm, error);
  if (failure) std::rethrow_exception(failure);
  if (!error.empty()) throw std::runtime_error("rank 0: " + error);
}

std::unique_ptr<Communicator> MakeSingleProcessCommunicator() {
  return std::make_unique<SingleProcessCommunicator>();
}

bool MpiBuilt() {
#if defined(GRIDPPO_MPI)
  return true;
#else
  return false;
#endif
}

bool LaunchedByMpi() {
  // Open MPI's mpirun sets OMPI_COMM_WORLD_SIZE; PMIx (mpirun, srun --mpi=pmix) PMIX_RANK; PMI-1/2 (srun
  // --mpi=pmi2, MPICH's hydra) PMI_RANK.
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

World::World([[maybe_unused]] int* argc, [[maybe_unused]] char*** argv) {
  if (g_world != nullptr) throw std::logic_error("ppo::World: one per process");
#if defined(GRIDPPO_MPI)
  if (LaunchedByMpi()) comm_ = MakeMpiCommunicator(argc, argv);
#endif
  if (!comm_) comm_ = MakeSingleProcessCommunicator();
  g_world = comm_.get();
}

World::~World() {
  g_world = nullptr;
#if defined(GRIDPPO_MPI)
  FinalizeMpi();  // a no-op unless MakeMpiCommunicator initialized MPI
#endif
}

Communicator& WorldCommunicator() {
  static SingleProcessCommunicator single;
  return g_world != nullptr ? *g_world : single;
}

}  // namespace gridppo::ppo

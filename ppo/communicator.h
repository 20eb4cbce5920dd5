// The processes one gridppo job spans, and the few collective operations it needs from them:
//   rank/size     -> which share of the work is this process's (a sweep's runs; later, a run's envs)
//   WaitForAll    -> a barrier that can give up, so a rank that died or hangs never holds the others forever
//   AllreduceSum  -> element-wise sums over ranks in rank order: the same bits on every rank and in every repeat
//   Allgather     -> every rank's values, in rank order, on every rank (the statistics' parallel merge)
//   GatherToRoot / Broadcast -> bytes to rank 0 and from it (checkpoints: rank 0 owns the run directory)
// Two implementations behind one interface: a single process (size 1, every collective the identity), used
// whenever gridppo is built without MPI or started without a launcher, and MPI's world (ppo/mpi_communicator.cc,
// built with GRIDPPO_MPI). ppo/ owns the seam because data-parallel training (the learner's gradient sum) is ppo's;
// tools/ only chooses the world once, in main.
//
//   int main(int argc, char** argv) {
//     gridppo::ppo::World world(&argc, &argv);       // MPI_Init only under mpirun/srun
//     gridppo::ppo::Communicator& comm = world.comm();
//     ... comm.rank() ... comm.AllreduceSum(grad) ...
//   }                                              // MPI_Finalize
//
// Threading: the collectives (WaitForAll, AllreduceSum, Abort) from the main thread only (MPI is initialized with
// MPI_THREAD_FUNNELED), in the same order on every rank; rank(), size() and Describe() from any thread.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace gridppo::ppo {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  bool root() const { return rank() == 0; }
  // "single process" or "MPI rank 1 of 4 (Open MPI v4.1.4 ...)".
  virtual std::string Describe() const = 0;

  // Every rank's `data` summed element-wise, the result in `data` on every rank. The sum runs in rank order
  // ((x0 + x1) + x2 ...) whatever the MPI library's reduction algorithm, so it is the same bits on every rank and
  // from one repeat to the next. Every rank passes the same length.
  virtual void AllreduceSum(std::span<double> data) = 0;
  virtual void AllreduceSum(std::span<float> data) = 0;
  virtual void AllreduceSum(std::span<int64_t> data) = 0;
  // Every rank's `mine` (the same length on every rank), concatenated in rank order into `all` on every rank;
  // all.size() == mine.size() * size().
  virtual void Allgather(std::span<const double> mine, std::span<double> all) = 0;
  // Every rank's bytes (any length each) concatenated in rank order into `all` on rank 0; `all` is left empty on the
  // other ranks. Bytes are unsigned char, as nn/safetensors.h holds files.
  virtual void GatherToRoot(std::span<const unsigned char> mine, std::vector<unsigned char>& all) = 0;
  // Rank 0's `bytes` (any length) onto every rank, replacing theirs.
  virtual void Broadcast(std::vector<unsigned char>& bytes) = 0;

  // A barrier that can give up: true once every rank has called it. While waiting it calls keep_waiting() every
  // poll_seconds and returns false as soon as that says no; the other ranks may then still be waiting (or dead),
  // so a caller that gave up ends the job with Abort rather than a normal exit, whose MPI_Finalize would wait too.
  virtual bool WaitForAll(const std::function<bool()>& keep_waiting, double poll_seconds) = 0;

  // Ends every rank of the job with this exit code (MPI_Abort; one process: std::exit after flushing stdio).
  [[noreturn]] virtual void Abort(int code) = 0;
};

// `comm` when it spans more than one rank, else nullptr: what the data-parallel code paths test for.
Communicator* SeveralRanks(Communicator* comm);

// Rank 0's `text` on every rank (a collective).
std::string BroadcastString(Communicator& comm, const std::string& text);

// Runs `work` on rank 0 only, and lets every rank know how it went: an exception there is rethrown on rank 0 and
// reported on the others as a std::runtime_error with its message, so no rank waits in a later collective for one
// that failed (rank 0 owns the run directory: its files are written and read there). A collective.
void OnRoot(Communicator& comm, const std::function<void()>& work);

// The single-process communicator: rank 0 of 1.
std::unique_ptr<Communicator> MakeSingleProcessCommunicator();

// True when this build has the MPI implementation (CMake option GRIDPPO_MPI).
bool MpiBuilt();
// True when a launcher started this process as an MPI rank (mpirun/mpiexec, or srun with PMI/PMIx): its
// environment names the rank. Without one gridppo never initializes MPI, so a plain `gridppo ...` stays an ordinary
// process (no MPI runtime started, nothing changed for any command).
bool LaunchedByMpi();

// The process's world for its whole life: MPI's (initialized here, finalized by the destructor) when built with
// MPI and launched as a rank, else the single process. One per process, made first thing in main.
class World {
 public:
  World(int* argc, char*** argv);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  Communicator& comm() { return *comm_; }

 private:
  std::unique_ptr<Communicator> comm_;
};

// The communicator of the process's World; the single process when there is no World (tests, the Python binding).
Communicator& WorldCommunicator();

}  // namespace gridppo::ppo

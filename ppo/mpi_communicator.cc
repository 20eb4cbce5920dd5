// MPI's world as a ppo::Communicator: MPI_COMM_WORLD, initialized with MPI_THREAD_FUNNELED (only the main thread
// calls MPI; the sweep's and the learner's worker threads never do). Errors return instead of aborting
// (MPI_ERRORS_RETURN), so a peer that died turns a collective into an exception or a barrier that gave up, not a
// silent abort.
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "ppo/communicator.h"

namespace gridppo::ppo {
namespace {

void Check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, text, &len);
  throw std::runtime_error(std::string("MPI: ") + what + " failed: " + std::string(text, len));
}

template <class T>
MPI_Datatype TypeOf();
template <>
MPI_Datatype TypeOf<double>() { return MPI_DOUBLE; }
template <>
MPI_Datatype TypeOf<float>() { return MPI_FLOAT; }
template <>
MPI_Datatype TypeOf<int64_t>() { return MPI_INT64_T; }

class MpiCommunicator final : public Communicator {
 public:
  MpiCommunicator() {
    Check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "MPI_Comm_rank");
    Check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "MPI_Comm_size");
    char version[MPI_MAX_LIBRARY_VERSION_STRING];
    int len = 0;
    MPI_Get_library_version(version, &len);
    library_.assign(version, len);
    library_ = library_.substr(0, library_.find_first_of(",\n"));
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  std::string Describe() const override {
    return "MPI rank " + std::to_string(rank_) + " of " + std::to_string(size_) + " (" + library_ + ")";
  }
  void AllreduceSum(std::span<double> data) override { SumInRankOrder(data); }
  void AllreduceSum(std::span<float> data) override { SumInRankOrder(data); }
  void AllreduceSum(std::span<int64_t> data) override { SumInRankOrder(data); }

  void Allgather(std::span<const double> mine, std::span<double> all) override {
    if (all.size() != mine.size() * static_cast<size_t>(size_)) throw std::invalid_argument("Allgather: all.size()");
    Check(MPI_Allgather(mine.data(), static_cast<int>(mine.size()), MPI_DOUBLE, all.data(),
                        static_cast<int>(mine.size()), MPI_DOUBLE, MPI_COMM_WORLD),
          "MPI_Allgather");
  }

  void GatherToRoot(std::span<const unsigned char> mine, std::vector<unsigned char>& all) override {
    const int n = Count(mine.size());
    counts_.assign(size_, 0);
    Check(MPI_Gather(&n, 1, MPI_INT, counts_.data(), 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Gather");
    all.clear();
    if (rank_ == 0) {
      offsets_.assign(size_, 0);
      size_t total = 0;
      for (int r = 0; r < size_; ++r) offsets_[r] = Count(total), total += static_cast<size_t>(counts_[r]);
      all.resize(total);
    }
    Check(MPI_Gatherv(mine.data(), n, MPI_BYTE, all.data(), counts_.data(), offsets_.data(), MPI_BYTE, 0,
                      MPI_COMM_WORLD),
          "MPI_Gatherv");
  }

  void Broadcast(std::vector<unsigned char>& bytes) override {
    int64_t n = static_cast<int64_t>(bytes.size());
    Check(MPI_Bcast(&n, 1, MPI_INT64_T, 0, MPI_COMM_WORLD), "MPI_Bcast");
    bytes.resize(static_cast<size_t>(n));
    // In pieces below 2^31 bytes: MPI counts are int.
    constexpr size_t kPiece = size_t{1} << 30;
    for (size_t off = 0; off < bytes.size(); off += kPiece) {
      const int len = static_cast<int>(std::min(kPiece, bytes.size() - off));
      Check(MPI_Bcast(bytes.data() + off, len, MPI_BYTE, 0, MPI_COMM_WORLD), "MPI_Bcast");
    }
  }

  bool WaitForAll(const std::function<bool()>& keep_waiting, double poll_seconds) override {
    MPI_Request req;
    Check(MPI_Ibarrier(MPI_COMM_WORLD, &req), "MPI_Ibarrier");
    auto next_poll = std::chrono::steady_clock::now();
    for (;;) {
      int done = 0;
      // A dead peer may surface here as an error (when the launcher lets the job live on): the barrier cannot
      // complete, which is what giving up reports.
      if (MPI_Test(&req, &done, MPI_STATUS_IGNORE) != MPI_SUCCESS) return false;
      if (done) return true;
      if (std::chrono::steady_clock::now() >= next_poll) {
        if (!keep_waiting()) return false;  // the request stays pending: the caller aborts the job
        next_poll += std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(poll_seconds));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  [[noreturn]] void Abort(int code) override {
    std::fflush(nullptr);
    MPI_Abort(MPI_COMM_WORLD, code);
    std::_Exit(code);  // MPI_Abort does not return; this satisfies [[noreturn]] if it ever did
  }

 private:
  // Gathers every rank's vector and adds them up locally in rank order: a fixed order that MPI_Allreduce does not
  // promise (its algorithm may pair ranks differently by size and count). R x the bytes of a ring allreduce, which
  // is small for a sweep's counters and a 110 KB gradient at the rank counts one node holds.
  template <class T>
  void SumInRankOrder(std::span<T> data) {
    if (size_ == 1 || data.empty()) return;
    gathered_.resize(data.size_bytes() * size_);
    T* all = reinterpret_cast<T*>(gathered_.data());
    Check(MPI_Allgather(data.data(), static_cast<int>(data.size()), TypeOf<T>(), all, static_cast<int>(data.size()),
                        TypeOf<T>(), MPI_COMM_WORLD),
          "MPI_Allgather");
    std::copy(all, all + data.size(), data.begin());
    for (int r = 1; r < size_; ++r) {
      const T* part = all + static_cast<size_t>(r) * data.size();
      for (size_t i = 0; i < data.size(); ++i) data[i] += part[i];
    }
  }

  static int Count(size_t n) {
    if (n > static_cast<size_t>(INT32_MAX)) throw std::length_error("MPI: a message of more than 2^31 bytes");
    return static_cast<int>(n);
  }

  int rank_ = 0, size_ = 1;
  std::string library_;
  std::vector<int> counts_, offsets_;  // GatherToRoot's per-rank byte counts and displacements
  std::vector<std::byte> gathered_;  // reused: a steady-state allreduce allocates nothing
};

}  // namespace

std::unique_ptr<Communicator> MakeMpiCommunicator(int* argc, char*** argv) {
  int provided = 0;
  Check(MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  if (provided < MPI_THREAD_FUNNELED) {
    throw std::runtime_error("MPI: the library does not provide MPI_THREAD_FUNNELED");
  }
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  return std::make_unique<MpiCommunicator>();
}

void FinalizeMpi() {
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  if (initialized && !finalized) MPI_Finalize();
}

}  // namespace gridppo::ppo

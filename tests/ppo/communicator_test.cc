// ppo::Communicator: the single-process world (what every run without a launcher gets) and, in the same file under
// mpirun -np 2 (communicator_mpi_tests, label mpi), MPI's: rank-order sums that give every rank the same bits,
// the barrier, and the rank each process was given.
#include "ppo/communicator.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <vector>

namespace gridppo::ppo {
namespace {

int LaunchedSize() {
  const char* s = std::getenv("OMPI_COMM_WORLD_SIZE");
  return s != nullptr ? std::atoi(s) : 1;
}

TEST(CommunicatorTest, TheWorldMatchesHowTheProcessWasStarted) {
  Communicator& comm = WorldCommunicator();
  EXPECT_EQ(comm.size(), LaunchedSize());
  EXPECT_EQ(comm.root(), comm.rank() == 0);
  if (LaunchedByMpi() && MpiBuilt()) {
    EXPECT_NE(comm.Describe().find("MPI rank " + std::to_string(comm.rank()) + " of"), std::string::npos)
        << comm.Describe();
  } else {
    EXPECT_EQ(comm.Describe(), "single process");
  }
}

TEST(CommunicatorTest, TheSingleProcessLeavesDataAsItIsAndNeverWaits) {
  auto comm = MakeSingleProcessCommunicator();
  EXPECT_EQ(comm->rank(), 0);
  EXPECT_EQ(comm->size(), 1);
  std::vector<float> f = {1.5f, -2.0f, 1e-8f};
  std::vector<int64_t> n = {7, -3};
  comm->AllreduceSum(std::span<float>(f));
  comm->AllreduceSum(std::span<int64_t>(n));
  EXPECT_EQ(f, (std::vector<float>{1.5f, -2.0f, 1e-8f}));
  EXPECT_EQ(n, (std::vector<int64_t>{7, -3}));
  EXPECT_TRUE(comm->WaitForAll([] { return false; }, 0.01));
}

// Rank r's contribution: values whose float sum depends on the order they are added in.
std::vector<float> Contribution(int r, size_t n) {
  std::vector<float> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = (r % 2 == 0 ? 1e8f : 1.0f) * static_cast<float>((i + 1) * (r + 1)) + 0.3f;
  return v;
}

TEST(CommunicatorTest, AllreduceSumsInRankOrderWithTheSameBitsOnEveryRank) {
  Communicator& comm = WorldCommunicator();
  const size_t n = 27528;  // the policy's gradient length (README, Scale-out)
  std::vector<float> v = Contribution(comm.rank(), n);
  comm.AllreduceSum(std::span<float>(v));
  std::vector<float> expected = Contribution(0, n);
  for (int r = 1; r < comm.size(); ++r) {
    const std::vector<float> c = Contribution(r, n);
    for (size_t i = 0; i < n; ++i) expected[i] += c[i];
  }
  EXPECT_EQ(std::memcmp(v.data(), expected.data(), n * sizeof(float)), 0);
  // The same bits on every rank: each rank's checksum, summed exactly as integers, is size x rank 0's.
  int64_t sum = 0;
  for (float x : v) {
    int32_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    sum += bits;
  }
  std::vector<int64_t> sums = {sum, comm.rank() == 0 ? sum : 0};
  comm.AllreduceSum(std::span<int64_t>(sums));
  EXPECT_EQ(sums[0], comm.size() * sums[1]);
  std::vector<double> d = {0.5 * (comm.rank() + 1)};
  comm.AllreduceSum(std::span<double>(d));
  EXPECT_EQ(d[0], 0.25 * comm.size() * (comm.size() + 1));
}

TEST(CommunicatorTest, EveryRankPassesTheBarrier) {
  Communicator& comm = WorldCommunicator();
  int polls = 0;
  EXPECT_TRUE(comm.WaitForAll([&] { return ++polls < 1000; }, 0.01));
}

}  // namespace
}  // namespace gridppo::ppo

#if defined(GRIDPPO_COMMUNICATOR_MAIN)
// Under mpirun: the process's World first, as main.cc makes it, then the tests.
int main(int argc, char** argv) {
  gridppo::ppo::World world(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
#endif

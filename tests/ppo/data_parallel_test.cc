// Data-parallel PPO under mpirun -np 2 (data_parallel_mpi_tests, label mpi): every rank builds the learner over the
// process's World and the tests run on both ranks at once, in the same order (each learner call is a collective).
//   - numerics: the first minibatch's gradient on 2 ranks against one process holding all the envs (each rank
//     builds that single-process learner too), and the slice's actions, keyed by the global env index;
//   - determinism: every rank holds the same parameters, and a repeat gives the same bits;
//   - checkpoints: a gathered checkpoint resumes bit-exactly on 2 ranks, reads as a one-process file for the policy,
//     and a learner on another rank count refuses it;
//   - the parameter-hash check: a rank whose weights moved stops every rank with DivergenceError.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "nn/safetensors.h"
#include "ppo/checkpoint.h"
#include "ppo/communicator.h"
#include "ppo/learner.h"
#include "ppo/trainer.h"
#include "temp_path.h"

namespace gridppo::ppo {
namespace {

// 8 envs (4 per rank), 64 steps, minibatches of 64: 8 minibatches per epoch, 3 updates.
Config SmallRun(const std::string& preset, std::vector<std::string> extra = {}) {
  std::vector<std::string> sets = {"env.n_envs=8", "ppo.n_steps=64", "ppo.batch_size=64", "ppo.n_epochs=2",
                                   "run.total_timesteps=1536"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return LoadConfig(preset, std::nullopt, sets);
}

Communicator& Ranks() {
  Communicator& comm = WorldCommunicator();
  EXPECT_EQ(comm.size(), 2) << "data_parallel_mpi_tests runs under mpirun -np 2";
  return comm;
}

// Rank 0's path on every rank (a temp name has the process id in it).
std::string SharedPath(Communicator& comm, const std::string& name) {
  return BroadcastString(comm, test::TempPath(name));
}

double RelativeError(const std::vector<float>& a, const std::vector<float>& b) {
  double num = 0, den = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    num += (static_cast<double>(a[i]) - b[i]) * (static_cast<double>(a[i]) - b[i]);
    den += static_cast<double>(b[i]) * b[i];
  }
  return std::sqrt(num / den);
}

std::vector<float> Params(const Learner& l) { return {l.net().params().begin(), l.net().params().end()}; }

TEST(DataParallelTest, TheFirstGradientOnTwoRanksMatchesOneProcessWithin1e6Relative) {
  Communicator& comm = Ranks();
  for (const char* preset : {"phase1", "phase2"}) {
    const Config cfg = SmallRun(preset);
    Learner ranks(cfg, &comm);
    Learner single(cfg);
    ASSERT_EQ(ranks.slice().n_envs, 4);
    ASSERT_EQ(ranks.slice().first_env, 4 * comm.rank());
    ranks.RunUpdate();
    single.RunUpdate();
    ASSERT_EQ(ranks.first_minibatch_gradient().size(), single.first_minibatch_gradient().size());
    const double err = RelativeError(ranks.first_minibatch_gradient(), single.first_minibatch_gradient());
    EXPECT_LT(err, 1e-6) << preset << " on rank " << comm.rank();
    if (comm.root()) std::printf("%s: first gradient, 2 ranks against 1: relative error %.3g\n", preset, err);
    EXPECT_GT(err, 0.0) << preset << ": a different summation order should show somewhere";
    // The slice acts as those envs do in one process: layouts and actions are keyed by the global index.
    const TrajectorySlab& mine = ranks.slab(0);
    const TrajectorySlab& all = single.slab(0);
    int differing = 0;
    for (int t = 0; t < cfg.ppo.n_steps; ++t) {
      for (int e = 0; e < 4; ++e) {
        differing += mine.action[mine.Index(t, e)] != all.action[all.Index(t, ranks.slice().first_env + e)];
      }
    }
    EXPECT_EQ(differing, 0) << preset << " on rank " << comm.rank();
    EXPECT_EQ(ranks.num_timesteps(), single.num_timesteps());
    // Statistics merged over the ranks: the whole batch's, up to summation order.
    for (size_t d = 0; d < ranks.vecnorm().obs_rms().mean().size(); ++d) {
      EXPECT_NEAR(ranks.vecnorm().obs_rms().mean()[d], single.vecnorm().obs_rms().mean()[d], 1e-9) << d;
    }
  }
}

TEST(DataParallelTest, EveryRankHoldsTheSameParametersAndARepeatGivesTheSameBits) {
  Communicator& comm = Ranks();
  for (const char* mode : {"run.mode=sync", "run.mode=async"}) {
    const Config cfg = SmallRun("phase2", {mode});
    std::vector<float> first;
    for (int repeat = 0; repeat < 2; ++repeat) {
      Learner l(cfg, &comm);
      while (!l.Done()) l.RunUpdate();
      const std::vector<float> p = Params(l);
      if (repeat == 0) {
        first = p;
      } else {
        EXPECT_TRUE(std::memcmp(p.data(), first.data(), p.size() * sizeof(float)) == 0) << mode << ": repeat";
      }
      // Rank 1's parameters against rank 0's: the same bits.
      std::vector<float> diff = p;
      if (comm.rank() == 1) {
        for (float& x : diff) x = -x;
      }
      comm.AllreduceSum(std::span<float>(diff));
      EXPECT_TRUE(std::all_of(diff.begin(), diff.end(), [](float x) { return x == 0.0f; })) << mode;
    }
  }
}

TEST(DataParallelTest, AGatheredCheckpointResumesBitExactlyAndReadsAsOneProcesssFile) {
  Communicator& comm = Ranks();
  const Config cfg = SmallRun("phase2");
  const std::string path = SharedPath(comm, "dp.safetensors");
  std::vector<float> straight;
  {
    Learner a(cfg, &comm);
    a.RunUpdate();
    SaveCheckpoint(path, a);
    while (!a.Done()) a.RunUpdate();
    straight = Params(a);
  }
  {
    Learner b(cfg, &comm);
    LoadCheckpoint(path, b);
    EXPECT_EQ(b.update(), 1);
    while (!b.Done()) b.RunUpdate();
    const std::vector<float> resumed = Params(b);
    EXPECT_TRUE(std::memcmp(resumed.data(), straight.data(), resumed.size() * sizeof(float)) == 0)
        << "rank " << comm.rank() << ": the resumed run left the uninterrupted one";
  }
  if (comm.root()) {
    // The file holds all 8 envs: the policy loads as any checkpoint's does, and one process refuses to resume it.
    const nn::SafetensorsFile f = nn::SafetensorsFile::Read(path);
    EXPECT_EQ(f.entries().at("rollout.obs").shape[0], 8);
    EXPECT_EQ(f.metadata().at(kRanksMetadata), "2");
    EXPECT_NO_THROW(LoadPolicy(path));
    Learner single(cfg);
    try {
      LoadCheckpoint(path, single);
      ADD_FAILURE() << "one process resumed a 2-rank checkpoint";
    } catch (const nn::CheckpointError& e) {
      EXPECT_NE(std::string(e.what()).find("written by a data-parallel run on 2 ranks, and this run has 1"),
                std::string::npos)
          << e.what();
    }
    std::filesystem::remove(path);
  }
}

TEST(DataParallelTest, RanksWhoseParametersDifferStopWithADivergenceErrorOnEveryRank) {
  Communicator& comm = Ranks();
  const std::string dir = SharedPath(comm, "diverged");
  SessionOptions o;
  o.out_dir = dir;
  o.evaluate = false;
  o.comm = &comm;
  o.check_every = 1;
  // Rank 1 alone nudges one weight after update 2: the next hash comparison must see it.
  o.after_update_for_test = [&comm](Learner& l) {
    if (comm.rank() == 1 && l.update() == 2) l.net().params()[0] += 1e-3f;
  };
  try {
    RunTrainingSession(SmallRun("phase2"), o);
    ADD_FAILURE() << "rank " << comm.rank() << " trained on with different parameters";
  } catch (const DivergenceError& e) {
    EXPECT_NE(std::string(e.what()).find("update 2: the data-parallel ranks' parameters differ (rank 0: "),
              std::string::npos)
        << e.what();
  }
  if (comm.root()) std::filesystem::remove_all(dir);
}

TEST(DataParallelTest, ASplitTheRanksCannotMakeIsRefusedWithTheKeyAndValue) {
  Communicator& comm = Ranks();
  try {
    Learner l(SmallRun("phase2", {"env.n_envs=7"}), &comm);
    ADD_FAILURE() << "7 envs were split over 2 ranks";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("env.n_envs = 7 cannot be split over 2 ranks"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace gridppo::ppo

// Under mpirun: the process's World first, as main.cc makes it, then the tests.
int main(int argc, char** argv) {
  gridppo::ppo::World world(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

// StateRegistry: one list writes and reads every entry; a bad tensor leaves every component untouched; every
// registered tensor of a learner survives save -> load -> save unchanged, and the file holds exactly the list.
#include "ppo/state_registry.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "ppo/checkpoint.h"
#include "temp_path.h"

namespace gridppo::ppo {
namespace {

using test::TempPath;

TEST(StateRegistryTest, WritesAndReadsEveryEntryAndChecksAllBeforeTouchingAny) {
  std::vector<float> a = {1.5f, -2.0f, 3.25f};
  double count = 7.0;
  StateRegistry reg;
  reg.AddSpan<float>("a", {3}, a);
  reg.AddValues<double>(
      "count", {1}, [&] { return std::vector<double>{count}; }, [&](const std::vector<double>& v) { count = v[0]; },
      [](const std::vector<double>& v) { return v[0] > 0 ? std::string() : std::string("must be > 0"); });
  EXPECT_EQ(reg.Names(), (std::vector<std::string>{"a", "count"}));
  const std::string path = TempPath("two.safetensors");
  reg.Write(path, {});
  a = {0, 0, 0};
  count = 0;
  reg.Read(nn::SafetensorsFile::Read(path));
  EXPECT_EQ(a, (std::vector<float>{1.5f, -2.0f, 3.25f}));
  EXPECT_EQ(count, 7.0);

  // A file whose second entry fails its check: the first entry is not restored either.
  count = -1;
  reg.Write(path, {});
  a = {9, 9, 9};
  try {
    reg.Read(nn::SafetensorsFile::Read(path));
    FAIL() << "read a count of -1";
  } catch (const nn::CheckpointError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": count must be > 0");
  }
  EXPECT_EQ(a, (std::vector<float>{9, 9, 9}));
  std::filesystem::remove(path);
}

TEST(StateRegistryTest, EveryLearnerTensorSurvivesARoundTripAndTheFileHoldsExactlyTheList) {
  const Config cfg = LoadConfig("phase4", std::nullopt,
                                {"ppo.n_steps=256", "env.n_envs=2", "run.total_timesteps=4096"});
  Learner a(cfg);
  a.RunUpdate();
  a.RunUpdate();
  const std::string p1 = TempPath("a.safetensors"), p2 = TempPath("b.safetensors");
  SaveCheckpoint(p1, a);
  Learner b(cfg);
  LoadCheckpoint(p1, b);
  SaveCheckpoint(p2, b);
  const nn::SafetensorsFile f1 = nn::SafetensorsFile::Read(p1), f2 = nn::SafetensorsFile::Read(p2);
  const std::vector<std::string> names = LearnerState(b).Names();
  std::set<std::string> listed(names.begin(), names.end());
  std::set<std::string> in_file;
  for (const auto& [name, entry] : f1.entries()) in_file.insert(name);
  EXPECT_EQ(listed, in_file);
  EXPECT_EQ(listed.size(), names.size()) << "a name is registered twice";
  EXPECT_TRUE(listed.count("oppo.bonus_inverse"));  // the theory phase 4 registers its bonus
  for (const auto& [name, e1] : f1.entries()) {
    const auto& e2 = f2.entries().at(name);
    EXPECT_EQ(e1.shape, e2.shape) << name;
    EXPECT_EQ(e1.end - e1.begin, e2.end - e2.begin) << name;
    const auto same = [&](auto zero) {
      using T = decltype(zero);
      return f1.Get<T>(name) == f2.Get<T>(name);
    };
    bool equal = false;
    switch (e1.dtype) {
      case nn::DType::kF32: equal = same(float{}); break;
      case nn::DType::kF64: equal = same(double{}); break;
      case nn::DType::kI32: equal = same(std::int32_t{}); break;
      case nn::DType::kI64: equal = same(std::int64_t{}); break;
      case nn::DType::kU8: equal = same(std::uint8_t{}); break;
      case nn::DType::kU64: equal = same(std::uint64_t{}); break;
    }
    EXPECT_TRUE(equal) << name;
  }
  std::filesystem::remove(p1);
  std::filesystem::remove(p2);
}

}  // namespace
}  // namespace gridppo::ppo

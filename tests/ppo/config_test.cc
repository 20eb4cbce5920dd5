// Config: the key registry, the three layers, the exact error messages, the embedded presets' values.
#include "ppo/config.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "nn/precision.h"
#include "ppo/config_keys.h"
#include "ppo/learner.h"
#include "ppo/preset_registry.h"

namespace gridppo::ppo {
namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::string OverrideError(const std::string& kv) {
  Config cfg;
  try {
    ApplyOverride(cfg, kv);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string LoadError(std::string_view preset, std::optional<std::string> file, std::vector<std::string> sets) {
  try {
    LoadConfig(preset, file, sets);
  } catch (const ConfigError& e) {
    return e.what();
  } catch (const ConfigFileError& e) {
    return std::string("file: ") + e.what();
  }
  return "(no error)";
}

TEST(ConfigErrorTest, UnknownKeySuggestsTheNearestKey) {
  EXPECT_EQ(OverrideError("ppo.lrr=1e-4"), "unknown key 'ppo.lrr' (did you mean 'ppo.lr'?)");
  EXPECT_EQ(OverrideError("ppo.n_envs=4"), "unknown key 'ppo.n_envs' (did you mean 'env.n_envs'?)");
  EXPECT_EQ(OverrideError("ppo.batchsize=4"), "unknown key 'ppo.batchsize' (did you mean 'ppo.batch_size'?)");
  EXPECT_EQ(OverrideError("completely.different=4"), "unknown key 'completely.different'");
}

TEST(ConfigErrorTest, WrongTypes) {
  EXPECT_EQ(OverrideError("ppo.n_steps=abc"), "ppo.n_steps must be an integer (got \"abc\")");
  EXPECT_EQ(OverrideError("ppo.n_steps=2.5"), "ppo.n_steps must be an integer (got 2.5)");
  EXPECT_EQ(OverrideError("ppo.lr=fast"), "ppo.lr must be a number (got \"fast\")");
  EXPECT_EQ(OverrideError("norm.norm_obs=yes"), "norm.norm_obs must be a boolean (true or false) (got \"yes\")");
  EXPECT_EQ(OverrideError("policy.pi=64"), "policy.pi must be a list of integers (got 64)");
  EXPECT_EQ(OverrideError("run.name=a/b"), "run.name may only contain letters, digits, '.', '_' and '-' (got \"a/b\")");
}

TEST(ConfigErrorTest, OutOfRange) {
  EXPECT_EQ(OverrideError("ppo.lr=-0.001"), "ppo.lr must be > 0 (got -0.001)");
  EXPECT_EQ(OverrideError("ppo.gamma=1.5"), "ppo.gamma must be in [0, 1] (got 1.5)");
  EXPECT_EQ(OverrideError("env.n_envs=0"), "env.n_envs must be in [1, 65536] (got 0)");
  EXPECT_EQ(OverrideError("ppo.batch_size=0"), "ppo.batch_size must be >= 1 (got 0)");
  EXPECT_EQ(OverrideError("ppo.shards=0"), "ppo.shards must be in [1, 1024] (got 0)");
  EXPECT_EQ(OverrideError("ppo.shards=1025"), "ppo.shards must be in [1, 1024] (got 1025)");
  EXPECT_EQ(OverrideError("ppo.batch_size=3000000000"), "ppo.batch_size must be <= 2147483647 (got 3000000000)");
  EXPECT_EQ(OverrideError("ppo.lr=inf"), "ppo.lr must be a finite number (got inf)");
  EXPECT_EQ(OverrideError("env.wall_prob=1.5"), "env.wall_prob must be in [0, 1] (got 1.5)");
  EXPECT_EQ(OverrideError("policy.pi=[64, 0]"), "policy.pi entries must be in [1, 4096] (got [64, 0])");
}

TEST(ConfigErrorTest, ANumberIsQuotedAsTyped) {
  // As parsed, these read "(got 1000)" and "(got 0)": true of the value, and no help finding what was wrong.
  EXPECT_EQ(OverrideError("env.n_envs=1e3"), "env.n_envs must be an integer (got 1e3)");
  EXPECT_EQ(OverrideError("ppo.lr=1e-400"), "ppo.lr must be > 0 (got 1e-400)");
  EXPECT_EQ(OverrideError("ppo.gamma=1.50"), "ppo.gamma must be in [0, 1] (got 1.50)");
  const std::string path = WriteTemp("as_typed.toml", "[env]\nn_envs = 1e3\n");
  EXPECT_EQ(LoadError("", path, {}), path + ":2:10: env.n_envs must be an integer (got 1e3)");
  const std::string gamma = WriteTemp("as_typed_gamma.toml", "ppo.gamma = 1.50 # comment\n");
  EXPECT_EQ(LoadError("", gamma, {}), gamma + ":1:13: ppo.gamma must be in [0, 1] (got 1.50)");
}

TEST(ConfigErrorTest, EnumListsItsValues) {
  EXPECT_EQ(OverrideError("ppo.lr_schedule=cosine"),
            "ppo.lr_schedule must be one of constant, linear, study (got \"cosine\")");
  EXPECT_EQ(OverrideError("oppo.bonus=\"ucb\""), "oppo.bonus must be one of none, study, elliptical (got \"ucb\")");
  // 76 task ids are too many to list: the message says where they are, and the nearest one.
  EXPECT_EQ(OverrideError("env.task=MiniGrid-DoorKey-7x7-v0"),
            "env.task must be one of the 76 task ids that `gridppo tasks` lists (gridppo.tasks() in Python) (did you "
            "mean 'MiniGrid-DoorKey-8x8-v0'?) (got \"MiniGrid-DoorKey-7x7-v0\")");
  EXPECT_EQ(OverrideError("env.task=Nope"),
            "env.task must be one of the 76 task ids that `gridppo tasks` lists (gridppo.tasks() in Python) (got "
            "\"Nope\")");
}

TEST(ConfigTest, TaskDefaultsToRobotToExitAndTakesMinigridIds) {
  Config c;
  EXPECT_EQ(c.env.task, engine::Task::kRobotToExit);
  ApplyOverride(c, "env.task=\"MiniGrid-FourRooms-v0\"");
  EXPECT_EQ(c.env.task, engine::Task::kFourRooms);
  EXPECT_EQ(c.env.Resolved().size, 19);
  EXPECT_EQ(c.env.MaxSteps(), 100);
}

TEST(ConfigErrorTest, MalformedOverride) {
  EXPECT_EQ(OverrideError("ppo.lr"), "--set expects key=value (got \"ppo.lr\")");
}

TEST(ConfigErrorTest, UnknownPresetListsTheValidOnes) {
  EXPECT_EQ(LoadError("phase9", std::nullopt, {}),
            "unknown preset 'phase9' (valid: crossing-ppo, doorkey-ppo, doorkey8-ppo, dynamic-obstacles-ppo, "
            "empty-ppo, empty8-ppo, fourrooms-ppo, gotodoor-ppo, keycorridor-ppo, lavagap-ppo, multiroom-ppo, phase1, "
            "phase1-vanilla, phase2, phase3, phase3-literal, phase3-published, phase4, phase4-literal, phase4-long, "
            "phase4-published, redbluedoors-ppo, unlock-ppo)");
}

TEST(ConfigErrorTest, CrossFieldRules) {
  EXPECT_EQ(LoadError("phase1", std::nullopt, {"ppo.batch_size=100"}),
            "n_steps * n_envs must be divisible by batch_size (got 2048 and 100)");
  EXPECT_EQ(LoadError("phase1", std::nullopt, {"env.n_envs=3", "ppo.batch_size=4096"}),
            "n_steps * n_envs must be divisible by batch_size (got 6144 and 4096)");
  EXPECT_EQ(LoadError("phase1", std::nullopt, {"env.view_size=6"}), "env.view_size must be odd and in [3, 11] (got 6)");
  EXPECT_EQ(LoadError("", std::nullopt, {"ppo.batch_size=1"}),
            "ppo.batch_size must be > 1 when ppo.normalize_advantage is true (got 1)");
  EXPECT_EQ(LoadError("", std::nullopt, {"policy.shared_trunk=true"}),
            "policy.vf must be empty when policy.shared_trunk is true (got [64, 64])");
  EXPECT_EQ(LoadError("phase3", std::nullopt, {"policy.vf=[]"}),
            "policy.vf must have a hidden layer when oppo.bonus is \"elliptical\" (got [])");
  EXPECT_EQ(LoadError("phase4-published", std::nullopt, {"env.n_envs=2"}),
            "env.n_envs must be 1 when run.loop is \"study\" (got 2)");
  EXPECT_EQ(LoadError("phase4-published", std::nullopt, {"oppo.multi_batch=2"}),
            "oppo.multi_batch must be 1 when run.loop is \"study\" (got 2); run.study_rounds sets the rounds");
  EXPECT_EQ(LoadError("phase4-published", std::nullopt, {"run.mode=async"}),
            "run.mode must be \"sync\" when run.loop is \"study\" (got \"async\")");
  EXPECT_EQ(LoadError("phase4-published", std::nullopt, {"run.total_timesteps=4000"}),
            "run.total_timesteps must be >= n_steps * n_envs * run.study_rounds when run.loop is \"study\" (got 4000 "
            "and 4096)");
  EXPECT_EQ(LoadError("phase2", std::nullopt, {"ppo.lr_floor=0.001"}),
            "ppo.lr_floor must be <= ppo.lr with the study schedule (got 0.001 and 0.00025)");
  EXPECT_EQ(LoadError("", std::nullopt, {"policy.shared_trunk=true", "policy.vf=[]"}), "(no error)");
}

// nn.precision reaches the network config and the printed TOML; on a CPU without AVX512_BF16 (forced through the
// seam) bf16 is refused when the config loads, naming the key, the value and the missing feature.
TEST(ConfigTest, PrecisionReachesTheNetworkAndIsRefusedWithoutTheCpuFeature) {
  EXPECT_EQ(LoadConfig("phase1", std::nullopt, {}).nn.precision, Precision::kFloat32);
  {
    const nn::ScopedCpuBf16Override has(true);
    const Config cfg = LoadConfig("phase1", std::nullopt, {"nn.precision=bf16"});
    EXPECT_EQ(PolicyConfig(cfg).precision, Precision::kBf16);
    const std::string text = ToToml(cfg);
    EXPECT_NE(text.find("[nn]\n"), std::string::npos) << text;
    EXPECT_NE(text.find("precision = \"bf16\"\n"), std::string::npos) << text;
    Config back;
    ApplyToml(back, text, "printed");
    EXPECT_EQ(back.nn.precision, Precision::kBf16);
  }
  const nn::ScopedCpuBf16Override lacks(false);
  EXPECT_EQ(LoadError("phase1", std::nullopt, {"nn.precision=bf16"}),
            "nn.precision = \"bf16\" needs the CPU feature AVX512_BF16 (vdpbf16ps), which this CPU lacks; use "
            "nn.precision = \"float32\"");
  EXPECT_EQ(OverrideError("nn.precision=fp16"), "nn.precision must be one of float32, bf16 (got \"fp16\")");
}

TEST(ConfigFileTest, ErrorsInAFileNameTheFileLineAndColumn) {
  const std::string path = WriteTemp("unknown_key.toml", "[ppo]\nlr = 2e-4\nlrr = 1e-4\n");
  EXPECT_EQ(LoadError("", path, {}), path + ":3:1: unknown key 'ppo.lrr' (did you mean 'ppo.lr'?)");
  const std::string bad_value = WriteTemp("bad_value.toml", "[env]\nn_envs = 4\n\n[ppo]\nn_steps = \"abc\"\n");
  EXPECT_EQ(LoadError("", bad_value, {}), bad_value + ":5:11: ppo.n_steps must be an integer (got \"abc\")");
  const std::string dotted = WriteTemp("dotted.toml", "ppo.lr = -1\n");
  EXPECT_EQ(LoadError("", dotted, {}), dotted + ":1:10: ppo.lr must be > 0 (got -1)");
}

TEST(ConfigFileTest, SyntaxErrorNamesFileLineAndColumn) {
  const std::string path = WriteTemp("syntax.toml", "[ppo]\nlr = = 3\n");
  const std::string message = LoadError("", path, {});
  EXPECT_EQ(message.rfind("file: " + path + ":2:6: TOML syntax error: ", 0), 0u) << message;
}

// Every value goes into each checkpoint's header: strings and lists are bounded when the config is validated, so
// no run can write a checkpoint its reader refuses (the header limit is 100 MB).
TEST(ConfigErrorTest, StringsAndListsThatGoIntoCheckpointsAreBounded) {
  EXPECT_EQ(LoadError("phase1", std::nullopt, {"run.name=" + std::string(200, 'a')}), "(no error)");
  EXPECT_EQ(LoadError("phase1", std::nullopt, {"run.name=" + std::string(201, 'a')}),
            "run.name must be at most 200 bytes long (got 201 bytes)");
  std::string layers = "[";
  for (int i = 0; i < 65; ++i) layers += (i ? ",4" : "4");
  EXPECT_EQ(LoadError("phase1", std::nullopt, {"policy.pi=" + layers + "]"}),
            "policy.pi must have at most 64 entries (got 65)");
  // Validate holds a config built in code (the Python binding, a checkpoint's stored config) to the same bounds.
  Config cfg = LoadConfig("phase1", std::nullopt, {});
  cfg.run.name = std::string(10'000'000, 'a');
  try {
    Validate(cfg);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "run.name must be at most 200 bytes long (got 10000000 bytes)");
  }
}

TEST(ConfigFileTest, MissingFileNamesThePath) {
  const std::string path = ::testing::TempDir() + "does_not_exist.toml";
  EXPECT_EQ(LoadError("", path, {}), "file: cannot read config file '" + path + "' (No such file or directory)");
  EXPECT_EQ(LoadError("", ::testing::TempDir(), {}),
            "file: cannot read config file '" + ::testing::TempDir() + "' (it is a directory, not a regular file)");
}

TEST(ConfigLayersTest, PresetThenFileThenOverridesInOrder) {
  const std::string path = WriteTemp("layers.toml", "[ppo]\nlr = 2e-4\nn_epochs = 5\n[policy]\npi = [32]\n");
  const std::vector<std::string> sets = {"ppo.lr=3e-4", "env.n_envs=16", "ppo.lr=4e-4",
                                         "ppo.lr_schedule=\"linear\"", "policy.vf=[128, 128]", "run.name=my-run"};
  const Config cfg = LoadConfig("phase4", path, sets);
  EXPECT_EQ(cfg.ppo.lr, 4e-4);                        // the last --set wins
  EXPECT_EQ(cfg.ppo.n_epochs, 5);                     // from the file
  EXPECT_EQ(cfg.policy.pi, std::vector<int>({32}));   // from the file
  EXPECT_EQ(cfg.policy.vf, std::vector<int>({128, 128}));
  EXPECT_EQ(cfg.env.n_envs, 16);
  EXPECT_EQ(cfg.ppo.lr_schedule, LrSchedule::kLinear);
  EXPECT_EQ(cfg.ppo.ent_coef, 0.002);                 // from the preset
  EXPECT_EQ(cfg.run.name, "my-run");
}

TEST(ConfigLayersTest, NoPresetGivesSb3Defaults) {
  const Config cfg = LoadConfig("", std::nullopt, {});
  EXPECT_EQ(cfg.ppo.n_steps, 2048);
  EXPECT_EQ(cfg.ppo.batch_size, 64);
  EXPECT_EQ(cfg.ppo.n_epochs, 10);
  EXPECT_EQ(cfg.ppo.lr, 3e-4);
  EXPECT_EQ(cfg.ppo.gamma, 0.99);
  EXPECT_EQ(cfg.ppo.gae_lambda, 0.95);
  EXPECT_EQ(cfg.ppo.clip_range, 0.2);
  EXPECT_EQ(cfg.ppo.ent_coef, 0.0);
  EXPECT_EQ(cfg.ppo.vf_coef, 0.5);
  EXPECT_EQ(cfg.ppo.max_grad_norm, 0.5);
  EXPECT_EQ(cfg.ppo.adam_eps, 1e-5);
  EXPECT_EQ(cfg.norm.clip_obs, 10.0);
  EXPECT_EQ(cfg.norm.clip_reward, 10.0);
  EXPECT_EQ(cfg.norm.epsilon, 1e-8);
  EXPECT_EQ(cfg.oppo.multi_batch, 1);
  EXPECT_EQ(cfg.oppo.bonus, BonusKind::kNone);
}

TEST(PresetTest, Phase1IsTheStudysCode) {
  const Config c = LoadConfig("phase1", std::nullopt, {});
  EXPECT_EQ(c.env.n_envs, 1);
  EXPECT_EQ(c.env.size, 10);
  EXPECT_EQ(c.env.wall_prob, 0.025);
  EXPECT_EQ(c.env.MaxSteps(), 400);
  EXPECT_TRUE(c.env.see_through_walls);
  EXPECT_EQ(c.ppo.n_steps, 2048);
  EXPECT_EQ(c.ppo.batch_size, 64);
  EXPECT_EQ(c.ppo.n_epochs, 10);
  EXPECT_EQ(c.ppo.lr, 1e-4);
  EXPECT_EQ(c.ppo.lr_schedule, LrSchedule::kConstant);
  EXPECT_EQ(c.ppo.gamma, 0.99);
  EXPECT_EQ(c.ppo.gae_lambda, 0.95);
  EXPECT_EQ(c.ppo.clip_range, 0.2);
  EXPECT_EQ(c.ppo.ent_coef, 0.01);
  EXPECT_EQ(c.ppo.vf_coef, 0.5);
  EXPECT_EQ(c.ppo.max_grad_norm, 0.5);
  EXPECT_TRUE(c.norm.norm_obs);
  EXPECT_TRUE(c.norm.norm_reward);
  EXPECT_EQ(c.norm.clip_obs, 10.0);
  EXPECT_EQ(c.norm.clip_reward, 10.0);
  EXPECT_EQ(c.policy.pi, std::vector<int>({64, 64}));
  EXPECT_EQ(c.policy.vf, std::vector<int>({64, 64}));
  EXPECT_EQ(c.policy.activation, Activation::kTanh);
  EXPECT_EQ(c.policy.init, InitScheme::kOrthogonal);
  EXPECT_EQ(c.run.total_timesteps, 100000);
  EXPECT_EQ(NumUpdates(c), 49);
  EXPECT_EQ(TrainedTimesteps(c), 100352);  // SB3 rounds up to whole rollouts
}

TEST(PresetTest, Phase1VanillaSwitchesEveryCodeLevelOptimizationOff) {
  const Config v = LoadConfig("phase1-vanilla", std::nullopt, {});
  EXPECT_EQ(v.policy.init, InitScheme::kDefault);
  EXPECT_EQ(v.policy.activation, Activation::kRelu);
  EXPECT_FALSE(v.norm.norm_obs);
  EXPECT_FALSE(v.norm.norm_reward);
  EXPECT_EQ(v.ppo.max_grad_norm, 0.0);
  EXPECT_EQ(v.ppo.lr_schedule, LrSchedule::kConstant);
  EXPECT_EQ(v.ppo.clip_range_vf, 0.0);
  // Everything else is phase1's.
  Config p = LoadConfig("phase1", std::nullopt, {});
  p.policy.init = v.policy.init;
  p.policy.activation = v.policy.activation;
  p.norm.norm_obs = p.norm.norm_reward = false;
  p.ppo.max_grad_norm = 0.0;
  p.run.name = v.run.name;
  EXPECT_TRUE(SameValues(p, v));
}

TEST(PresetTest, Phase2DiffersFromPhase1OnlyWhereTheStudySays) {
  const Config c = LoadConfig("phase2", std::nullopt, {});
  EXPECT_EQ(c.ppo.lr, 2.5e-4);
  EXPECT_EQ(c.ppo.lr_schedule, LrSchedule::kStudy);
  EXPECT_EQ(c.ppo.lr_floor, 1e-5);
  EXPECT_EQ(c.ppo.n_steps, 4096);
  EXPECT_EQ(c.norm.clip_obs, 5.0);
  EXPECT_EQ(c.run.total_timesteps, 300000);
  Config p = LoadConfig("phase1", std::nullopt, {});
  p.ppo.lr = 2.5e-4;
  p.ppo.lr_schedule = LrSchedule::kStudy;
  p.ppo.n_steps = 4096;
  p.norm.clip_obs = 5.0;
  p.run.total_timesteps = 300000;
  p.run.name = "phase2";
  EXPECT_TRUE(SameValues(p, c));
}

TEST(PresetTest, LiteralPhase3AndPhase4) {
  const Config c3 = LoadConfig("phase3-literal", std::nullopt, {});
  EXPECT_EQ(c3.ppo.lr, 2.5e-4);
  EXPECT_EQ(c3.ppo.lr_schedule, LrSchedule::kConstant);
  EXPECT_EQ(c3.ppo.n_steps, 2048);
  EXPECT_EQ(c3.ppo.batch_size, 512);
  EXPECT_EQ(c3.ppo.n_epochs, 10);
  EXPECT_EQ(c3.ppo.ent_coef, 0.005);
  EXPECT_EQ(c3.ppo.vf_coef, 0.5);
  EXPECT_EQ(c3.ppo.max_grad_norm, 0.5);
  EXPECT_EQ(c3.norm.clip_obs, 10.0);
  EXPECT_TRUE(c3.norm.norm_reward);
  EXPECT_EQ(c3.oppo.multi_batch, 4);
  EXPECT_TRUE(c3.oppo.reward_scale);
  EXPECT_EQ(c3.oppo.reward_clip, 5.0);
  EXPECT_EQ(c3.oppo.bonus, BonusKind::kStudy);
  EXPECT_EQ(c3.oppo.beta0, 0.05);
  EXPECT_TRUE(c3.oppo.q_reward);
  EXPECT_EQ(c3.run.total_timesteps, 300000);
  EXPECT_EQ(UpdateSize(c3), 8192);
  EXPECT_EQ(NumUpdates(c3), 37);

  const Config c4 = LoadConfig("phase4-literal", std::nullopt, {});
  EXPECT_EQ(c4.ppo.lr_schedule, LrSchedule::kStudy);
  EXPECT_EQ(c4.ppo.lr_floor, 1e-5);
  EXPECT_EQ(c4.ppo.ent_coef, 0.002);
  EXPECT_EQ(c4.oppo.multi_batch, 2);
  EXPECT_EQ(c4.norm.clip_reward, 5.0);
  EXPECT_EQ(c4.policy.init, InitScheme::kOrthogonal);
  EXPECT_EQ(c4.policy.activation, Activation::kTanh);
  EXPECT_EQ(c4.policy.pi, std::vector<int>({64, 64}));
  Config p = c3;
  p.ppo.lr_schedule = LrSchedule::kStudy;
  p.ppo.ent_coef = 0.002;
  p.oppo.multi_batch = 2;
  p.norm.clip_reward = 5.0;
  p.run.name = "phase4-literal";
  EXPECT_TRUE(SameValues(p, c4));
}

// The three readings share every hyperparameter outside the OPPO+ section (and the published loop's keys).
Config WithOppoOf(Config c, const Config& from) {
  c.oppo = from.oppo;
  c.run.loop = from.run.loop;
  c.run.study_rounds = from.run.study_rounds;
  c.run.name = from.run.name;
  return c;
}

TEST(PresetTest, TheoryPhasesKeepTheStudysHyperparameters) {
  for (const std::string base : {"phase3", "phase4"}) {
    const Config theory = LoadConfig(base, std::nullopt, {});
    const Config literal = LoadConfig(base + "-literal", std::nullopt, {});
    EXPECT_TRUE(SameValues(WithOppoOf(literal, theory), theory)) << base;
    EXPECT_EQ(theory.oppo.multi_batch, literal.oppo.multi_batch) << base;
    EXPECT_EQ(theory.oppo.bonus, BonusKind::kElliptical);
    EXPECT_TRUE(theory.oppo.truncate);
    EXPECT_FALSE(theory.oppo.q_reward);
    EXPECT_FALSE(theory.oppo.reward_scale);
    EXPECT_EQ(theory.run.loop, RunLoop::kLearn);
  }
}

TEST(PresetTest, PublishedPhasesAreTheScriptsLoopAroundPlainPpo) {
  for (const auto& [base, rounds, updates] : {std::tuple{"phase3", 4, 144}, std::tuple{"phase4", 2, 146}}) {
    const Config pub = LoadConfig(std::string(base) + "-published", std::nullopt, {});
    const Config literal = LoadConfig(std::string(base) + "-literal", std::nullopt, {});
    EXPECT_TRUE(SameValues(WithOppoOf(literal, pub), pub)) << base;
    EXPECT_EQ(pub.run.loop, RunLoop::kStudy);
    EXPECT_EQ(pub.run.study_rounds, rounds);
    EXPECT_EQ(pub.oppo.multi_batch, 1);
    EXPECT_EQ(pub.oppo.bonus, BonusKind::kNone);
    EXPECT_FALSE(pub.oppo.q_reward || pub.oppo.reward_scale || pub.oppo.truncate);
    // total // (n_steps * K) iterations of K updates: 36 x 4 and 73 x 2.
    EXPECT_EQ(NumUpdates(pub), updates) << base;
    EXPECT_EQ(TrainedTimesteps(pub), updates * 2048) << base;
  }
}

TEST(PresetTest, Phase4LongIsPhase4OverFourTimesTheSteps) {
  const Config lng = LoadConfig("phase4-long", std::nullopt, {});
  Config p = LoadConfig("phase4", std::nullopt, {});
  p.run.total_timesteps = 1200000;
  p.run.name = "phase4-long";
  EXPECT_TRUE(SameValues(p, lng));
}

TEST(PresetTest, EveryPresetSetsEveryKeyAndCommentsEveryLine) {
  ASSERT_EQ(PresetSources().size(), 23u);
  for (const PresetSource& p : PresetSources()) {
    std::istringstream lines{std::string(p.toml)};
    std::set<std::string> keys;
    std::string section, line;
    while (std::getline(lines, line)) {
      if (line.empty() || line[0] == '#') continue;
      if (line[0] == '[') {
        section = line.substr(1, line.find(']') - 1);
        continue;
      }
      EXPECT_NE(line.find('#'), std::string::npos) << p.name << ": uncommented line: " << line;
      keys.insert(section + "." + line.substr(0, line.find(' ')));
    }
    for (const KeySpec& spec : ConfigKeys()) EXPECT_EQ(keys.count(std::string(spec.key)), 1u) << p.name << " " << spec.key;
    EXPECT_EQ(keys.size(), ConfigKeys().size()) << p.name;
    EXPECT_EQ(LoadConfig(p.name, std::nullopt, {}).run.name, p.name);
  }
}

TEST(ConfigPrintTest, ToTomlRoundTripsEveryPreset) {
  for (const std::string& name : PresetNames()) {
    const Config cfg = LoadConfig(name, std::nullopt, {"ppo.lr=0.000123", "policy.vf=[]", "policy.shared_trunk=true"});
    const std::string text = ToToml(cfg);
    Config back;
    ApplyToml(back, text, "printed");
    EXPECT_TRUE(SameValues(cfg, back)) << name << "\n" << text;
  }
  const std::string text = ToToml(LoadConfig("phase2", std::nullopt, {}));
  EXPECT_NE(text.find("# initial Adam learning rate (lr0 of the schedule) (> 0)\nlr = 0.00025\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("lr_schedule = \"study\"\n"), std::string::npos);
  EXPECT_NE(text.find("clip_obs = 5.0\n"), std::string::npos);
}

TEST(ConfigPrintTest, DescribeKeysHasOneRowPerKey) {
  const std::string table = DescribeKeys();
  for (const KeySpec& spec : ConfigKeys()) {
    EXPECT_NE(table.find("| `" + std::string(spec.key) + "` | "), std::string::npos) << spec.key;
  }
  EXPECT_NE(table.find("| `ppo.lr_schedule` | enum | `\"constant\"` | constant, linear, study | "), std::string::npos)
      << table;
  EXPECT_NE(table.find("| `policy.pi` | int list | `[64, 64]` | each in [1, 4096] | "), std::string::npos);
}

TEST(ConfigKeysTest, RegistryIsConsistent) {
  std::set<std::string_view> seen;
  for (const KeySpec& spec : ConfigKeys()) {
    EXPECT_TRUE(seen.insert(spec.key).second) << "duplicate " << spec.key;
    EXPECT_FALSE(spec.doc.empty()) << spec.key;
    EXPECT_EQ(spec.type == KeyType::kEnum, !spec.choices.empty()) << spec.key;
    // Every default already satisfies its own range.
    const Config defaults;
    Config c;
    EXPECT_NO_THROW(ApplyOverride(c, std::string(spec.key) + "=" + FormatKeyValue(spec, spec.get(defaults))))
        << spec.key;
  }
  EXPECT_EQ(FindKey("ppo.lr")->type, KeyType::kFloat);
  EXPECT_EQ(FindKey("nope"), nullptr);
}

TEST(ConfigKeysTest, FormatDoubleIsShortestAndReadable) {
  EXPECT_EQ(FormatDouble(3e-4), "3e-4");
  EXPECT_EQ(FormatDouble(1e-8), "1e-8");
  EXPECT_EQ(FormatDouble(1e20), "1e20");
  EXPECT_EQ(FormatDouble(2.5e-4), "0.00025");
  EXPECT_EQ(FormatDouble(-0.001), "-0.001");
  EXPECT_EQ(FormatDouble(1.5e-300), "1.5e-300");
  EXPECT_EQ(FormatKeyValue(*FindKey("norm.clip_obs"), KeyValue{10.0}), "10.0");
  EXPECT_EQ(FormatKeyValue(*FindKey("ppo.lr"), KeyValue{3e-4}), "3e-4");
}

TEST(ConfigDerivedTest, SizesAndSeeds) {
  Config c;
  c.env.n_envs = 8;
  c.ppo.n_steps = 128;
  c.oppo.multi_batch = 3;
  c.run.total_timesteps = 10000;
  EXPECT_EQ(RolloutSize(c), 1024);
  EXPECT_EQ(UpdateSize(c), 3072);
  EXPECT_EQ(NumUpdates(c), 4);
  EXPECT_EQ(TrainedTimesteps(c), 12288);
  c.run.total_timesteps = 3072;
  EXPECT_EQ(NumUpdates(c), 1);
  c.run.seed = 7;
  EXPECT_EQ(EvalSeed(c), 7 + (std::int64_t{1} << 32));
}

}  // namespace
}  // namespace gridppo::ppo

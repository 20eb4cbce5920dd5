// The run configuration: preset TOML -> user TOML file -> `--set key=value` overrides -> Config -> Validate().
//
// Config is plain data, one struct per section; values that follow from others (sizes per update, the number of
// updates, the eval seed) are computed by the functions at the bottom and never stored. Every key, its type, doc,
// range or enum values lives in one registry (ppo/config_keys.h); loading, `--set`, printing and the docs table all
// derive from it.
//
//   Config cfg = LoadConfig("phase4", "my.toml", {"ppo.lr=3e-4", "env.n_envs=16"});
//   std::cout << ToToml(cfg);            // what --print-config prints
//   int64_t updates = NumUpdates(cfg);   // total_timesteps rounded up to whole updates, as SB3 does
//
// Errors: bad keys/values throw ConfigError (std::invalid_argument); unreadable files and TOML syntax errors throw
// ConfigFileError (std::runtime_error). Messages name the key, the rule and the bad value, e.g.
// `ppo.lr must be > 0 (got -0.001)`; errors from a file are prefixed with `<file>:<line>:<column>: `.
//
// Threading: plain data and pure functions; safe to call from any thread.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "engine/env_config.h"
#include "nn/network_choices.h"

namespace gridppo::ppo {

class ConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class ConfigFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class LrSchedule { kConstant, kLinear, kStudy };
// The network's own enums: the config names nn's choices rather than mirroring them.
using Activation = nn::Activation;
using InitScheme = nn::Init;
using Precision = nn::Precision;
enum class BonusKind { kNone, kStudy, kElliptical };
enum class BonusScope { kMultiBatch, kEpisode };
enum class BonusFeatures { kState, kStateAction };
enum class QRewardScope { kEpisode, kMultiBatch };
enum class RunMode { kSync, kAsync };
enum class RunLoop { kLearn, kStudy };

// engine::EnvConfig (size, wall_prob, max_steps, view_size, see_through_walls, ensure_solvable) plus the env count.
struct EnvSection : engine::EnvConfig {
  int n_envs = 1;
};

// Defaults are SB3 2.3.2's PPO defaults.
struct PpoSection {
  int n_steps = 2048;
  int batch_size = 64;
  int n_epochs = 10;
  double lr = 3e-4;
  LrSchedule lr_schedule = LrSchedule::kConstant;
  double lr_floor = 1e-5;
  int lr_rollbacks = 0;  // how often --on-nonfinite=rollback halved lr and lr_floor in this run
  double gamma = 0.99;
  double gae_lambda = 0.95;
  double clip_range = 0.2;
  double clip_range_vf = 0.0;  // 0 = off (SB3's None)
  bool normalize_advantage = true;
  double ent_coef = 0.0;
  double vf_coef = 0.5;
  double max_grad_norm = 0.5;  // 0 = off
  double target_kl = 0.0;      // 0 = off (SB3's None)
  double adam_eps = 1e-5;
  // Not SB3's: each minibatch's forward/backward is split into this many fixed column blocks, computed on the worker
  // threads and summed in block order (ppo/loss.h). Results depend on it (the float summation order), never on the
  // thread count. 1 (one unsharded pass) is what the presets and the SB3 figures use; `--set ppo.shards=2` puts a
  // single training run on both cores. A minibatch smaller than it runs one column per shard.
  int shards = 1;
};

// Defaults are SB3 VecNormalize's constructor defaults.
struct NormConfig {
  bool norm_obs = true;
  bool norm_reward = true;
  double clip_obs = 10.0;
  double clip_reward = 10.0;
  double epsilon = 1e-8;
};

// Defaults are SB3's MlpPolicy for PPO.
struct PolicySection {
  std::vector<int> pi = {64, 64};
  std::vector<int> vf = {64, 64};
  Activation activation = Activation::kTanh;
  InitScheme init = InitScheme::kOrthogonal;
  bool shared_trunk = false;
};

// How the network computes, apart from what it is: float32 is SB3's arithmetic (and the default).
struct NnSection {
  Precision precision = Precision::kFloat32;
};

// Defaults switch every OPPO+ element off (plain PPO) but give each parameter the paper's value.
struct OppoSection {
  int multi_batch = 1;
  bool reward_scale = false;
  double reward_clip = 5.0;
  BonusKind bonus = BonusKind::kNone;
  double beta0 = 0.05;
  double bonus_lambda = 1.0;
  BonusScope bonus_scope = BonusScope::kMultiBatch;
  BonusFeatures bonus_features = BonusFeatures::kState;
  bool q_reward = false;
  QRewardScope q_reward_scope = QRewardScope::kEpisode;
  bool truncate = false;
};

// The bound of every thread count: run.threads, --threads of every subcommand, --jobs, the Python VectorEnv's
// threads. 0 means all cores where a count of workers is asked for.
inline constexpr int kMaxThreads = 1024;
// The bound of ppo.shards: each shard holds a gradient buffer and a workspace of its own.
inline constexpr int kMaxShards = 1024;

struct RunSection {
  std::int64_t total_timesteps = 100000;
  std::int64_t seed = 0;
  int threads = 0;  // 0 = all cores
  RunMode mode = RunMode::kSync;
  int max_policy_lag = 1;
  RunLoop loop = RunLoop::kLearn;
  int study_rounds = 1;
  int checkpoint_every = 10;  // updates; 0 = only the final checkpoint
  int eval_episodes = 5000;
  std::int64_t eval_seed_offset = std::int64_t{1} << 32;
  std::string name;
};

struct Config {
  EnvSection env;
  PpoSection ppo;
  NormConfig norm;
  PolicySection policy;
  NnSection nn;
  OppoSection oppo;
  RunSection run;
};

// Builds a Config: defaults, then the named preset (empty = none), then the TOML file (if any), then each
// "key=value" override in order; then Validate(). The first error throws.
Config LoadConfig(std::string_view preset, const std::optional<std::string>& toml_path,
                  const std::vector<std::string>& overrides);

// Applies TOML text on top of cfg (single-key checks only). source names the text in error messages (a path, or
// "preset 'phase1'").
void ApplyToml(Config& cfg, std::string_view toml_text, std::string_view source);
void ApplyTomlFile(Config& cfg, const std::string& path);
void ApplyPreset(Config& cfg, std::string_view preset);
// One "key=value"; the value is read as a TOML value (so `[128, 128]`, `true`, `3e-4`, `"study"` or bare `study`).
void ApplyOverride(Config& cfg, std::string_view key_equals_value);

// Cross-field rules (divisibility, odd view size, ...) and the engine's EnvConfig::Validate.
void Validate(const Config& cfg);

// The effective config as TOML, every key preceded by its doc as a comment; ApplyToml(ToToml(c)) reproduces c.
std::string ToToml(const Config& cfg);
// A markdown table of every key: key, type, default, range or values, doc.
std::string DescribeKeys();
// True when every registered key has the same value in a and b.
bool SameValues(const Config& a, const Config& b);
// The embedded preset names, sorted.
std::vector<std::string> PresetNames();

// ---- Derived values ----
// Transitions per rollout: n_steps * n_envs.
std::int64_t RolloutSize(const Config& cfg);
// Transitions per PPO update: multi_batch rollouts collected with one policy.
std::int64_t UpdateSize(const Config& cfg);
// total_timesteps is read as SB3 reads it: learn() keeps collecting while num_timesteps < total_timesteps, so the
// run is rounded up to whole updates (phase1: 49 rollouts of 2048 = 100,352 steps). With run.loop = "study" the
// published scripts' outer loop runs total // (n_steps * study_rounds) iterations of study_rounds updates each,
// rounded down (phase 3: 36 x 4 = 144 updates of 2048).
std::int64_t NumUpdates(const Config& cfg);

std::int64_t TrainedTimesteps(const Config& cfg);
// Eval layouts come from seed + eval_seed_offset, a stream disjoint from training's for any offset >= 1.
std::int64_t EvalSeed(const Config& cfg);

}  // namespace gridppo::ppo

// Learner <-> safetensors: every state tensor written by SaveCheckpoint is read back by LoadCheckpoint.
#include "ppo/checkpoint.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <exception>
#include <map>
#include <limits>
#include <memory>

#include "engine/state_check.h"
#include "nn/parameter_io.h"
#include "nn/safetensors.h"
#include "ppo/doing.h"
#include "ppo/state_registry.h"

namespace gridppo::ppo {
namespace {

using nn::TensorToWrite;
using Shape = std::vector<std::int64_t>;

std::int64_t I(size_t n) { return static_cast<std::int64_t>(n); }

constexpr std::int64_t kNoMax = std::numeric_limits<std::int64_t>::max();

// A counter's or flag's domain: "" or "[3] = -1 is outside 0..1" (the registry puts the tensor's name in front).
template <typename T>
std::string AllIn(const std::vector<T>& v, std::int64_t lo, std::int64_t hi) {
  for (size_t i = 0; i < v.size(); ++i) {
    const auto x = static_cast<std::int64_t>(v[i]);
    if (x < lo || x > hi) {
      return "[" + std::to_string(i) + "] = " + std::to_string(x) +
             (hi == kNoMax ? " is negative" : " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
    }
  }
  return "";
}

// "" when every value is >= lo (> lo when strict), else which one is not.
template <typename T>
std::string AllAtLeast(const std::vector<T>& v, double lo, bool strict = false) {
  for (size_t i = 0; i < v.size(); ++i) {
    if (strict ? !(v[i] > lo) : !(v[i] >= lo)) {
      return fmt::format("[{}] = {} must be {} {}", i, v[i], strict ? ">" : ">=", lo);
    }
  }
  return "";
}
const auto kNonNegative = [](const auto& v) { return AllAtLeast(v, 0.0); };
const auto kPositive = [](const auto& v) { return AllAtLeast(v, 0.0, true); };

// The per-layer tensors of a flat parameter layout (the weights, Adam's moments), under SB3's names + prefix; each
// value finite (the registry's rule) and, where given, passing `check`.
void AddLayout(StateRegistry& reg, const nn::ActorCritic& net, std::span<float> flat, const std::string& prefix,
               std::function<std::string(const std::vector<float>&)> check = {}) {
  for (const TensorToWrite& t : nn::LayoutTensors(net, flat, prefix)) {
    std::int64_t n = 1;
    for (std::int64_t d : t.shape) n *= d;
    const size_t offset = static_cast<size_t>(static_cast<const float*>(t.data) - flat.data());
    reg.AddSpan<float>(t.name, t.shape, flat.subspan(offset, static_cast<size_t>(n)), check);
  }
}

// The policy's entries: the network's weights, then the VecNormalize statistics.
void RegisterPolicy(StateRegistry& reg, nn::ActorCritic& net, VecNormalize& vn, std::int64_t n_envs) {
  const std::int64_t obs = vn.dim();
  AddLayout(reg, net, net.params(), "");
  // VecNormalize's statistics are staged in one state and imported once, with the last of its tensors.
  auto st = std::make_shared<VecNormalizeState>(vn.ExportState());
  const auto one = [](double& x) { return std::span<double>(&x, 1); };
  reg.AddSpan<double>("vecnorm.obs_mean", {obs}, st->obs_mean);
  reg.AddSpan<double>("vecnorm.obs_var", {obs}, st->obs_var, kNonNegative);
  reg.AddSpan<double>("vecnorm.obs_count", {1}, one(st->obs_count), kPositive);
  reg.AddSpan<double>("vecnorm.ret_mean", {1}, one(st->ret_mean));
  reg.AddSpan<double>("vecnorm.ret_var", {1}, one(st->ret_var), kNonNegative);
  reg.AddSpan<double>("vecnorm.ret_count", {1}, one(st->ret_count), kPositive);
  reg.AddValues<double>(
      "vecnorm.returns", {n_envs}, [st] { return st->returns; },
      [&vn, st](const std::vector<double>& r) {
        st->returns = r;
        vn.ImportState(*st);
      });
}

}  // namespace

StateRegistry LearnerState(Learner& learner) {
  const Config& cfg = learner.config();
  nn::ActorCritic& net = learner.net();
  // Per-env tensors hold this rank's slice (all the envs in one process); SplitOverRanks marks them.
  const std::int64_t n_envs = learner.slice().n_envs, obs = cfg.env.ObsSize();
  StateRegistry reg;
  RegisterPolicy(reg, net, learner.vecnorm_, n_envs);
  reg.SplitOverRanks();  // vecnorm.returns, the policy's last entry
  nn::Adam& adam = learner.adam_;
  // Adam's state is set as a whole (step, m, v); the moments are staged here and set with the step.
  auto m1 = std::make_shared<std::vector<float>>(adam.exp_avg().begin(), adam.exp_avg().end());
  auto m2 = std::make_shared<std::vector<float>>(adam.exp_avg_sq().begin(), adam.exp_avg_sq().end());
  AddLayout(reg, net, *m1, "adam.exp_avg.");
  AddLayout(reg, net, *m2, "adam.exp_avg_sq.", kNonNegative);
  // The bias corrections raise beta to the step in double: past 2^53 steps the count is no longer exact (a run
  // takes one step per minibatch, so no run gets near it).
  reg.AddValues<std::int64_t>(
      "adam.step", {1}, [&adam] { return std::vector<std::int64_t>{adam.step()}; },
      [&adam, m1, m2](const std::vector<std::int64_t>& s) { adam.SetState(s[0], *m1, *m2); },
      [](const std::vector<std::int64_t>& s) { return AllIn<std::int64_t>(s, 0, std::int64_t{1} << 53); });

  // The rollout: the engine's own state columns (walls, agents, step counts, episode RNG, obs), mid-episode, and
  // the pending obs. Live in sync mode; in async mode the resume point the last trained update ended on.
  // A read env column is also staged into a scratch env of the same shape, and the whole state is checked there
  // (engine::FindStateError) before anything is restored: a CRC-valid file with an agent off the grid is refused,
  // never stepped.
  const RolloutState ro = learner.rollout().CheckpointState();
  const engine::BatchedEnv& live = learner.rollout().env();
  struct Scratch {
    std::unique_ptr<engine::BatchedEnv> env;
    std::vector<engine::StateColumn> columns;
  };
  auto scratch = std::make_shared<Scratch>();
  for (size_t i = 0; i < ro.env.size(); ++i) {
    const engine::StateColumn& c = ro.env[i];
    const std::span<std::uint8_t> bytes(reinterpret_cast<std::uint8_t*>(c.bytes.data()), c.bytes.size());
    reg.AddSpan<std::uint8_t>("env." + std::string(c.name), {I(c.bytes.size())}, bytes,
                              [&live, scratch, i](const std::vector<std::uint8_t>& v) {
                                if (!scratch->env) {
                                  scratch->env = std::make_unique<engine::BatchedEnv>(
                                      live.config(), live.num_envs(), live.seed(), live.block_size());
                                  scratch->columns = scratch->env->StateColumns();
                                }
                                std::memcpy(scratch->columns[i].bytes.data(), v.data(), v.size());
                                return std::string();
                              });
    reg.SplitOverRanks();
  }
  reg.AddCheck([scratch] {
    const std::string why = scratch->env ? engine::FindStateError(*scratch->env) : std::string();
    return why.empty() ? why : "env." + why;
  });
  reg.AddSpan<float>("rollout.obs", {n_envs, obs}, ro.obs);
  reg.SplitOverRanks();
  reg.AddSpan<std::uint8_t>("rollout.episode_starts", {n_envs}, ro.episode_starts,
                            [](const std::vector<std::uint8_t>& v) { return AllIn<std::uint8_t>(v, 0, 1); });
  reg.SplitOverRanks();
  reg.AddSpan<std::int64_t>("rollout.vector_steps", {1}, std::span<std::int64_t>(ro.vector_steps, 1),
                            [](const std::vector<std::int64_t>& v) { return AllIn<std::int64_t>(v, 0, kNoMax); });
  reg.AddValues<std::int64_t>(
      "learner.counters", {3},
      [&learner] {
        return std::vector<std::int64_t>{learner.update(), learner.num_timesteps(), learner.n_gradient_epochs()};
      },
      [&learner](const std::vector<std::int64_t>& c) { learner.RestoreCounters(c[0], c[1], c[2]); },
      [](const std::vector<std::int64_t>& c) { return AllIn<std::int64_t>(c, 0, kNoMax); });

  // The last-100-episodes window, oldest first. The lengths are staged first so that the returns' check can hold
  // the two to the same length; both land when the returns are set.
  EpisodeInfoBuffer& ep = learner.episodes_;
  auto lengths = std::make_shared<std::vector<std::int32_t>>();
  reg.AddValues<std::int32_t>(
      "episodes.lengths", {StateRegistry::kAnyLength},
      [&ep] { return std::vector<std::int32_t>(ep.lengths().begin(), ep.lengths().end()); },
      [](const std::vector<std::int32_t>&) {},
      [lengths](const std::vector<std::int32_t>& l) {
        *lengths = l;
        return AllIn<std::int32_t>(l, 0, kNoMax);
      });
  reg.AddValues<double>(
      "episodes.returns", {StateRegistry::kAnyLength},
      [&ep] { return std::vector<double>(ep.returns().begin(), ep.returns().end()); },
      [&ep, lengths](const std::vector<double>& r) {
        ep.Clear();
        for (size_t i = 0; i < r.size(); ++i) ep.Add(r[i], (*lengths)[i]);
      },
      [lengths](const std::vector<double>& r) {
        return r.size() != lengths->size() || r.size() > EpisodeInfoBuffer::kCapacity
                   ? std::string("and episodes.lengths disagree in size")
                   : std::string();
      });

  // Whose state this is: checked against the learner's own config before anything is restored, so a checkpoint of
  // another run is refused whole.
  const RunIdentity own = IdentityOf(cfg);
  reg.AddValues<std::int64_t>(
      "run.identity", {2},
      [own] { return std::vector<std::int64_t>{static_cast<std::int64_t>(own.config_hash), own.seed}; },
      [](const std::vector<std::int64_t>&) {},
      [own](const std::vector<std::int64_t>& id) {
        const RunIdentity theirs{static_cast<std::uint64_t>(id[0]), id[1]};
        return theirs == own ? std::string()
                             : fmt::format("is {}, but the run's config has {}: the checkpoint is another run's",
                                           Describe(theirs), Describe(own));
      });
  reg.AddValues<double>(
      "learner.seconds", {4},
      [&learner] {
        const TimeSplit& t = learner.time_split();
        return std::vector<double>{learner.train_seconds(), t.rollout, t.gae, t.update};
      },
      [&learner](const std::vector<double>& t) { learner.RestoreTimes(t[0], TimeSplit{t[1], t[2], t[3]}); },
      kNonNegative);

  // OPPO+ state: the reward scaler's statistics, q_reward, the elliptical bonus's inverses.
  RewardScaler& scaler = learner.reward_scaler_;
  reg.AddValues<double>(
      "oppo.reward_rms", {3},
      [&scaler] {
        const RunningMeanStd& r = scaler.rms();
        return std::vector<double>{r.mean()[0], r.var()[0], r.count()};
      },
      [&scaler](const std::vector<double>& x) {
        scaler.mutable_rms().SetState(std::span<const double>(&x[0], 1), std::span<const double>(&x[1], 1), x[2]);
      },
      [](const std::vector<double>& x) {  // mean, var, count
        return x[1] < 0 || x[2] < 0 ? fmt::format("[{}] = {} must be >= 0", x[1] < 0 ? 1 : 2, x[1] < 0 ? x[1] : x[2])
                                    : std::string();
      });
  reg.AddSpan<float>("oppo.q_reward", {n_envs}, std::span<float>(learner.q_));
  reg.SplitOverRanks();
  if (EllipticalBonus* b = learner.rollout().shared_bonus()) {
    reg.AddValues<double>(
        "oppo.bonus_inverse", {b->slots(), b->dim(), b->dim()},
        [b] {
          std::vector<double> inv;
          for (int s = 0; s < b->slots(); ++s) {
            inv.insert(inv.end(), b->inverse(s).data(), b->inverse(s).data() + b->inverse(s).size());
          }
          return inv;
        },
        [b](const std::vector<double>& inv) {
          const size_t per = static_cast<size_t>(b->dim()) * b->dim();
          for (int s = 0; s < b->slots(); ++s) std::copy_n(inv.data() + s * per, per, b->mutable_inverse(s).data());
        });
  }
  return reg;
}

RunIdentity IdentityOf(const Config& cfg) {
  Config c = cfg;
  const Config defaults;
  c.run.threads = defaults.run.threads;
  c.run.total_timesteps = defaults.run.total_timesteps;
  // A rollback halves the rates and counts it: the identity takes the rates before it (halving is exact).
  c.ppo.lr = std::ldexp(cfg.ppo.lr, cfg.ppo.lr_rollbacks);
  c.ppo.lr_floor = std::ldexp(cfg.ppo.lr_floor, cfg.ppo.lr_rollbacks);
  c.ppo.lr_rollbacks = defaults.ppo.lr_rollbacks;
  const std::string toml = ToToml(c);
  return {Fnv1a64({reinterpret_cast<const unsigned char*>(toml.data()), toml.size()}), cfg.run.seed};
}

std::uint64_t Fnv1a64(std::span<const unsigned char> bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char b : bytes) h = (h ^ b) * 1099511628211ull;
  return h;
}

std::string Describe(const RunIdentity& id) { return fmt::format("config hash {:016x}, seed {}", id.config_hash, id.seed); }

void SaveCheckpoint(const std::string& path, Learner& learner) {
  std::map<std::string, std::string> metadata{{"config", ToToml(learner.config())},
                                              {"policy", nn::ToJson(learner.net().config())},
                                              {"gridppo", kCheckpointFormat}};
  Communicator* comm = learner.communicator();
  if (comm == nullptr) {
    LearnerState(learner).Write(path, metadata);
    return;
  }
  metadata[kRanksMetadata] = std::to_string(comm->size());
  const StateRegistry reg = LearnerState(learner);
  // Every rank takes part in the gathers; only rank 0's write can fail, and OnRoot tells the others.
  std::exception_ptr failure;
  try {
    reg.WriteGathered(path, metadata, *comm);
  } catch (...) {
    failure = std::current_exception();
  }
  OnRoot(*comm, [&] {
    if (failure) std::rethrow_exception(failure);
  });
}

namespace {
// A checkpoint file's bytes, parsed and checked for being a learner checkpoint (`path` names it in messages).
nn::SafetensorsFile CheckpointFromBytes(std::vector<unsigned char> bytes, const std::string& path) {
  if (!nn::HasSafetensorsHeader(bytes)) {
    throw nn::CheckpointError(path + ": not a gridppo checkpoint (not even a safetensors file: no JSON header after "
                              "the 8-byte length)");
  }
  nn::SafetensorsFile f = nn::SafetensorsFile::Parse(std::move(bytes), path);
  auto it = f.metadata().find("gridppo");
  if (it == f.metadata().end() || it->second != kCheckpointFormat) {
    throw nn::CheckpointError(path + ": not a gridppo learner checkpoint (metadata 'gridppo' is " +
                              (it == f.metadata().end() ? std::string("missing") : "'" + it->second + "'") +
                              ", expected '" + kCheckpointFormat + "')");
  }
  if (!f.metadata().count("config")) throw nn::CheckpointError(path + ": metadata 'config' is missing");
  return f;
}

nn::SafetensorsFile ReadCheckpointFile(const std::string& path) {
  return CheckpointFromBytes(nn::SafetensorsFile::ReadBytes(path), path);
}
}  // namespace

Config CheckpointConfig(const std::string& path) {
  nn::SafetensorsFile f = ReadCheckpointFile(path);
  Config cfg;
  ApplyToml(cfg, f.metadata().at("config"), path + " (metadata 'config')");
  Validate(cfg);
  return cfg;
}

LoadedPolicy LoadPolicy(const std::string& path) {
  const nn::SafetensorsFile f = ReadCheckpointFile(path);
  Config cfg;
  ApplyToml(cfg, f.metadata().at("config"), path + " (metadata 'config')");
  Validate(cfg);
  LoadedPolicy p{cfg, nn::ActorCritic(PolicyConfig(cfg), static_cast<std::uint64_t>(cfg.run.seed)),
                 VecNormalize(cfg.env.ObsSize(), cfg.env.n_envs, cfg.norm, cfg.ppo.gamma)};
  StateRegistry reg;
  RegisterPolicy(reg, p.net, p.vecnorm, cfg.env.n_envs);
  reg.Read(f);
  p.vecnorm.set_training(false);
  return p;
}

CheckpointProgress ReadCheckpointProgress(const std::string& path) {
  const nn::SafetensorsFile f = ReadCheckpointFile(path);
  if (!f.Has("run.identity")) {
    throw nn::CheckpointError(path + ": run.identity is missing (a checkpoint from an older gridppo cannot be resumed)");
  }
  const Shape two{2}, three{3}, four{4};
  const std::vector<std::int64_t> id = f.Get<std::int64_t>("run.identity", &two);
  const std::vector<std::int64_t> counters = f.Get<std::int64_t>("learner.counters", &three);
  const std::vector<double> seconds = f.Get<double>("learner.seconds", &four);
  return {{static_cast<std::uint64_t>(id[0]), id[1]}, counters[0], counters[1], seconds[0]};
}

namespace {
template <typename T>
void AppendValues(const nn::SafetensorsFile& f, const std::string& name, std::string& out) {
  const std::vector<T> v = f.Get<T>(name);
  out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}
}  // namespace

std::string RunStateBytes(const std::string& path) {
  const nn::SafetensorsFile f = nn::SafetensorsFile::Read(path);
  std::string out;
  for (const auto& [key, value] : f.metadata()) {
    if (key != "crc32") out += key + '\0' + value + '\0';
  }
  for (const auto& [name, e] : f.entries()) {
    out += name + '\0' + std::to_string(static_cast<int>(e.dtype)) + nn::ShapeString(e.shape) + '\0';
    if (name == "learner.seconds") continue;
    switch (e.dtype) {
      case nn::DType::kF32: AppendValues<float>(f, name, out); break;
      case nn::DType::kF64: AppendValues<double>(f, name, out); break;
      case nn::DType::kI32: AppendValues<std::int32_t>(f, name, out); break;
      case nn::DType::kI64: AppendValues<std::int64_t>(f, name, out); break;
      case nn::DType::kU8: AppendValues<std::uint8_t>(f, name, out); break;
      case nn::DType::kU64: AppendValues<std::uint64_t>(f, name, out); break;
    }
  }
  return out;
}

namespace {
int CheckpointRanks(const nn::SafetensorsFile& f) {
  auto it = f.metadata().find(kRanksMetadata);
  if (it == f.metadata().end()) return 1;
  // The whole text, as the writer prints it, and at least one rank: "-1", "0", "2x" or " 2" come from an edit,
  // and naming them as a launch ("use mpirun -np -1") would send the user the wrong way.
  const std::string& text = it->second;
  int ranks = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), ranks);
  if (ec != std::errc() || end != text.data() + text.size() || ranks < 1) {
    throw nn::CheckpointError(f.path() + ": metadata '" + kRanksMetadata + "' is '" + text +
                              "', not a rank count (a whole number, 1 or more)");
  }
  return ranks;
}
}  // namespace

void LoadCheckpoint(const std::string& path, Learner& learner) {
  Doing doing("reading checkpoint '" + path + "'");
  Communicator* comm = learner.communicator();
  const int ranks = comm != nullptr ? comm->size() : 1;
  // Rank 0 reads the file (it owns the run directory) and sends its bytes to the others; every rank then checks
  // the same bytes, so a bad file fails everywhere alike.
  std::vector<unsigned char> bytes;
  if (comm != nullptr) {
    OnRoot(*comm, [&] { bytes = nn::SafetensorsFile::ReadBytes(path); });
    comm->Broadcast(bytes);
  } else {
    bytes = nn::SafetensorsFile::ReadBytes(path);
  }
  const nn::SafetensorsFile f = CheckpointFromBytes(std::move(bytes), path);
  if (const int written = CheckpointRanks(f); written != ranks) {
    throw nn::CheckpointError(fmt::format(
        "{}: written by a data-parallel run on {} rank{}, and this run has {}: a run resumes only on as many ranks "
        "as it trained on (their float sums differ); use {}",
        path, written, written == 1 ? "" : "s", ranks,
        written == 1 ? std::string("a single process") : fmt::format("mpirun -np {}", written)));
  }
  LearnerState(learner).Read(f, comm != nullptr ? comm->rank() : 0, ranks);
}

}  // namespace gridppo::ppo

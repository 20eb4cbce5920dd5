// RunTrainingSession: the learner loop plus everything a run directory needs around it.
#include "ppo/trainer.h"

#include <fmt/format.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "nn/atomic_file.h"
#include "nn/safetensors.h"
#include "nn/user_file.h"
#include "ppo/checkpoint.h"
#include "ppo/config_keys.h"
#include "ppo/progress_csv.h"
#include "ppo/progress_logger.h"

namespace gridppo::ppo {
namespace fs = std::filesystem;

namespace {

// config.toml, eval.json, summary.md, best_score.txt and a cut progress.csv: the checkpoints' durability.
void WriteTextAtomically(const fs::path& path, const std::string& text) { WriteRunFile(path.string(), text); }

void EnsureWritableDir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create output directory {}: {}", dir.string(), ec.message()));
  const fs::path probe = dir / ".gridppo-write-test";
  std::ofstream out(probe);
  if (!out) throw std::runtime_error(fmt::format("output directory {} is not writable", dir.string()));
  out.close();
  fs::remove(probe, ec);
}

// Resident set size of this process in MiB (VmRSS), or NaN where /proc is unavailable. Read once per update.
double RssMib() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::strtod(line.c_str() + 6, nullptr) / 1024.0;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

// The first non-finite quantity of the last update ("train/loss", "a gradient", ...), or empty when all are finite.
// Losses are the update's means, so a NaN in any minibatch shows; gradients are the last minibatch's (unclipped);
// parameters are the new weights, which every earlier non-finite gradient would have reached through Adam.
std::string NonFiniteQuantity(const Learner& learner, double* value) {
  for (const char* key : {"train/loss", "train/value_loss", "train/policy_gradient_loss", "train/entropy_loss"}) {
    auto it = learner.diagnostics().find(key);
    if (it != learner.diagnostics().end() && !std::isfinite(it->second)) {
      *value = it->second;
      return key;
    }
  }
  const auto scan = [value](std::span<const float> xs, const char* what) -> std::string {
    for (size_t i = 0; i < xs.size(); ++i) {
      if (!std::isfinite(xs[i])) {
        *value = xs[i];
        return fmt::format("{} #{}", what, i);
      }
    }
    return "";
  };
  if (std::string q = scan(learner.net().grads(), "gradient"); !q.empty()) return q;
  return scan(learner.net().params(), "policy parameter");
}

// progress.csv checked and cut back to its header and the rows of updates 1..update (ppo/progress_csv.h): rows past
// the checkpoint belong to updates a resume redoes, and a row cut short by a kill goes with them.
// Read through the user-file helper: a FIFO or /dev/zero under the name is refused, not read for ever.
void TruncateProgress(const fs::path& csv, const std::vector<std::string>& columns, int64_t update) {
  const std::optional<std::string> text = nn::ReadUserFileIfPresent(csv.string(), nn::kMaxRunLogBytes, "progress file");
  if (!text) return;
  WriteTextAtomically(csv, ProgressToKeep(*text, columns, update, csv.string()));
}

// The one number of best_score.txt or best_pending.txt, or nullopt when the file is missing or holds none; the file
// is read through the user-file helper (a FIFO planted there is an error, not a hang).
template <typename T>
std::optional<T> ReadRunNumber(const fs::path& path, const char* what) {
  const std::optional<std::string> text = nn::ReadUserFileIfPresent(path.string(), nn::kMaxRunNoteBytes, what);
  if (!text) return std::nullopt;
  std::istringstream in(*text);
  T v{};
  if (in >> v) return v;
  return std::nullopt;
}

// Before a resume touches anything: the checkpoint must be this run's (its identity is config.toml's) and within
// the run's budget.
void CheckResumable(const fs::path& latest, const fs::path& config_toml, const Config& cfg) {
  const CheckpointProgress p = ReadCheckpointProgress(latest.string());
  const RunIdentity own = IdentityOf(cfg);
  if (p.identity != own) {
    throw nn::CheckpointError(fmt::format("cannot resume: {} is another run's checkpoint ({}) than {} ({})",
                                          latest.string(), Describe(p.identity), config_toml.string(),
                                          Describe(own)));
  }
  if (p.timesteps > TrainedTimesteps(cfg)) {
    throw nn::CheckpointError(fmt::format(
        "cannot resume: {} is at {} timesteps, past the run's budget of {} (run.total_timesteps = {})",
        latest.string(), p.timesteps, TrainedTimesteps(cfg), cfg.run.total_timesteps));
  }
}

// Temp files of atomic writes a kill interrupted; nothing else names files this way.
void RemoveStaleTempFiles(const fs::path& checkpoints) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(checkpoints, ec)) {
    const std::string name = e.path().filename().string();
    if (nn::IsAtomicTempFile(name)) {
      fs::remove(e.path(), ec);
    }
  }
}

size_t CountLines(const fs::path& path) {
  std::istringstream in(nn::ReadUserFileIfPresent(path.string(), nn::kMaxRunLogBytes, "rollback log").value_or(""));
  size_t n = 0;
  for (std::string line; std::getline(in, line);) n += !line.empty();
  return n;
}

void AppendLine(const fs::path& path, const std::string& line) {
  std::ofstream out(path, std::ios::app);
  out << line << "\n";
  out.flush();
  if (!out) throw CheckpointWriteError(fmt::format("cannot write {}", path.string()));
}

double Better(const EvalResult& r) { return r.success_rate * 1e6 - r.mean_steps; }

std::string SummaryMarkdown(const Config& cfg, const SessionResult& r, const Communicator* comm) {
  std::string s = fmt::format("# gridppo run `{}`\n\n", r.out_dir);
  s += fmt::format("- preset/name: {}\n- seed: {}\n- timesteps: {}\n- training time: {:.2f} s (rollout {:.2f} s, "
                   "GAE {:.3f} s, update {:.2f} s)\n- env steps/s: {:.0f}\n\n",
                   cfg.run.name.empty() ? "(custom)" : cfg.run.name, cfg.run.seed, r.timesteps, r.train_seconds,
                   r.split.rollout, r.split.gae, r.split.update,
                   r.train_seconds > 0 ? static_cast<double>(r.timesteps) / r.train_seconds : 0.0);
  if (comm != nullptr && r.allreduce.minibatches > 0) {
    s += fmt::format("- data-parallel: {} ranks of {} envs; this session's minibatch collectives on rank 0: {:.3f} s "
                     "over {} minibatches ({:.1f} us and {} bytes sent each)\n\n",
                     comm->size(), cfg.env.n_envs / comm->size(), r.allreduce.seconds, r.allreduce.minibatches,
                     1e6 * r.allreduce.seconds / static_cast<double>(r.allreduce.minibatches),
                     r.allreduce.bytes / r.allreduce.minibatches);
  }
  if (r.clean.episodes > 0) {
    s += "| protocol | episodes | success | mean steps | steps on success | optimality ratio | study Avg. Reward |\n";
    s += "|---|---|---|---|---|---|---|\n";
    for (const EvalResult* e : {&r.clean, &r.study}) {
      s += fmt::format("| {} | {} | {:.1f}% | {:.1f} | {:.2f} | {:.3f} | {} |\n",
                       e->study_protocol ? "study (stochastic, stats updating)"
                                         : (e->deterministic ? "clean (deterministic)" : "clean (stochastic)"),
                       e->episodes, 100 * e->success_rate, e->mean_steps, e->mean_steps_success, e->optimality_ratio,
                       e->study_protocol ? fmt::format("{:.3f}", e->study_avg_reward) : std::string("-"));
    }
  }
  return s;
}

}  // namespace

bool EvaluateBoth(const nn::ActorCritic& net, const VecNormalize& vecnorm, const Config& cfg, int episodes,
                  bool deterministic, EvalResult& clean, EvalResult& study, const std::function<bool()>& stop) {
  EvalOptions o;
  o.episodes = episodes;
  o.deterministic = deterministic;
  o.seed = static_cast<uint64_t>(EvalSeed(cfg));
  o.stop_requested = stop;
  clean = Evaluate(net, net.params(), vecnorm, cfg.env, o);
  if (clean.stopped) return false;
  o.study_protocol = true;
  study = Evaluate(net, net.params(), vecnorm, cfg.env, o);
  return !study.stopped;
}

void WriteRunFile(const std::string& path, const std::string& text) {
  try {
    nn::WriteFileAtomically(path, text);
  } catch (const nn::FileWriteError& e) {
    throw CheckpointWriteError(fmt::format("cannot write {}", e.what()));
  }
}

std::string ProvenanceJson(const EvalProvenance& from) {
  const nlohmann::json j = {{"written_by", from.written_by},
                            {"run_identity", fmt::format("{:016x}", from.identity.config_hash)},
                            {"seed", from.identity.seed},
                            {"timesteps", from.timesteps}};
  return j.dump();
}

std::string EvalJson(const EvalResult& clean, const EvalResult& study, const EvalProvenance& from) {
  nlohmann::json j = nlohmann::json::parse(ToJson(clean));
  j["study_avg_reward"] = std::isfinite(study.study_avg_reward) ? nlohmann::json(study.study_avg_reward) : nullptr;
  j["study"] = nlohmann::json::parse(ToJson(study));
  j["provenance"] = nlohmann::json::parse(ProvenanceJson(from));
  return j.dump(2);
}

namespace {

// Rank 0's value on every rank (rank 0 decides what its run directory and its evaluation say).
int64_t FromRoot(Communicator* comm, int64_t value) {
  if (comm == nullptr) return value;
  int64_t v = comm->root() ? value : 0;
  comm->AllreduceSum(std::span<int64_t>(&v, 1));
  return v;
}

// True on every rank when it is true on any (a signal may reach the ranks at different updates).
bool OnAnyRank(Communicator* comm, bool value) {
  if (comm == nullptr) return value;
  int64_t v = value ? 1 : 0;
  comm->AllreduceSum(std::span<int64_t>(&v, 1));
  return v > 0;
}

// The parameters' bytes hashed: equal on every rank while the ranks agree.
int64_t ParameterHash(const Learner& learner) {
  const std::span<const float> p = learner.net().params();
  return static_cast<int64_t>(
      Fnv1a64({reinterpret_cast<const unsigned char*>(p.data()), p.size_bytes()}));
}

void CheckSameParameters(Communicator& comm, const Learner& learner) {
  std::vector<int64_t> hashes(static_cast<size_t>(comm.size()), 0);
  hashes[static_cast<size_t>(comm.rank())] = ParameterHash(learner);
  comm.AllreduceSum(std::span<int64_t>(hashes));
  if (std::all_of(hashes.begin(), hashes.end(), [&](int64_t h) { return h == hashes[0]; })) return;
  std::string list;
  for (size_t r = 0; r < hashes.size(); ++r) {
    list += fmt::format("{}rank {}: {:016x}", r ? ", " : "", r, static_cast<std::uint64_t>(hashes[r]));
  }
  throw DivergenceError(fmt::format(
      "update {}: the data-parallel ranks' parameters differ ({}); every rank must apply the same update, so the "
      "run stops here (the last checkpoint is kept)",
      learner.update(), list));
}

}  // namespace

std::string ResumeCheckpoint(const std::string& dir) {
  const fs::path checkpoints = fs::path(dir) / "checkpoints";
  std::error_code ec;
  const fs::path latest = checkpoints / "latest.safetensors";
  if (fs::exists(fs::symlink_status(latest, ec))) return latest.string();
  // No latest: the save order (best -> update_N -> latest) was cut before the first latest. The newest update_N by
  // its number; best is written first in an update, so it is the newest when it is past that.
  fs::path newest;
  int64_t newest_update = -1;
  for (const auto& e : fs::directory_iterator(checkpoints, ec)) {
    const std::string name = e.path().filename().string();
    constexpr std::string_view kPrefix = "update_", kSuffix = ".safetensors";
    if (name.size() < kPrefix.size() + 6 + kSuffix.size() || name.size() > kPrefix.size() + 18 + kSuffix.size() ||
        name.rfind(kPrefix, 0) != 0 || name.compare(name.size() - kSuffix.size(), kSuffix.size(), kSuffix) != 0) {
      continue;
    }
    const std::string digits = name.substr(kPrefix.size(), name.size() - kPrefix.size() - kSuffix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const int64_t update = std::stoll(digits);
    if (update > newest_update) newest_update = update, newest = e.path();
  }
  const fs::path best = checkpoints / "best.safetensors";
  if (fs::exists(fs::symlink_status(best, ec))) {
    if (newest.empty()) return best.string();
    try {
      // The header's update: ReadCheckpointProgress refuses what is no whole checkpoint, and then update_N stands.
      if (ReadCheckpointProgress(best.string()).update > newest_update) return best.string();
    } catch (const std::exception&) {
    }
  }
  return newest.string();
}

SessionResult RunTrainingSession(const Config& config, const SessionOptions& opt) {
  Communicator* const comm = SeveralRanks(opt.comm);
  const bool root = comm == nullptr || comm->root();
  // Rank 0's file work: in one process it simply runs; with ranks, its errors reach every rank.
  const auto on_root = [comm](const std::function<void()>& work) {
    if (comm == nullptr) {
      work();
    } else {
      OnRoot(*comm, work);
    }
  };
  const fs::path dir(opt.out_dir);
  on_root([&] {
    EnsureWritableDir(dir);
    EnsureWritableDir(dir / "checkpoints");
  });
  const fs::path latest = dir / "checkpoints" / "latest.safetensors";
  const fs::path best = dir / "checkpoints" / "best.safetensors";
  const fs::path best_score_file = dir / "checkpoints" / "best_score.txt";
  const fs::path progress_csv = dir / "progress.csv";
  const fs::path rollback_log = dir / "rollbacks.log";

  // The update whose quick evaluation a stop interrupted (written before that update's latest checkpoint): a
  // resume from that checkpoint runs the evaluation first, so the best pick is the uninterrupted run's.
  const fs::path best_pending = dir / "checkpoints" / "best_pending.txt";

  // A rollback changes the learning rate, so the session works on its own copy of the config.
  Config cfg = config;
  std::vector<std::string> log_keys = LearnerLogKeys();
  log_keys.push_back("time/rss_mib");
  auto learner = std::make_unique<Learner>(cfg, comm);
  double best_score = -1e300;
  // The newest whole checkpoint on disk (what a rollback reloads and a failed write leaves): latest once written, or
  // the one a resume started from.
  fs::path last_good;
  if (opt.resume) {
    std::string from;
    on_root([&] {
      from = ResumeCheckpoint(dir.string());
      if (from.empty()) {
        throw std::runtime_error(fmt::format("cannot resume: {} holds no checkpoint (no latest.safetensors, "
                                             "update_NNNNNN.safetensors or best.safetensors)",
                                             (dir / "checkpoints").string()));
      }
      CheckResumable(from, dir / "config.toml", cfg);
      RemoveStaleTempFiles(dir / "checkpoints");
    });
    if (comm != nullptr) from = BroadcastString(*comm, from);
    LoadCheckpoint(from, *learner);
    last_good = from;
    on_root([&] {
      TruncateProgress(progress_csv, log_keys, learner->update());
      // The config may differ from config.toml in the keys a resume may change (a raised run.total_timesteps,
      // run.threads): config.toml keeps what the run now trains with.
      WriteTextAtomically(dir / "config.toml", ToToml(cfg));
      // The best score so far, so that a resumed run picks the same best checkpoint as an uninterrupted one.
      if (const auto s = ReadRunNumber<double>(best_score_file, "best score file")) best_score = *s;
    });
  } else {
    on_root([&] { WriteTextAtomically(dir / "config.toml", ToToml(cfg)); });
  }
  std::unique_ptr<ProgressLogger> logger;
  if (root) logger = std::make_unique<ProgressLogger>(log_keys, progress_csv.string(), opt.resume, opt.verbose);
  learner->set_logger(logger.get());

  // Every write goes through here: a failure names the file and says the previous checkpoint is still there.
  // The wall-clock training time is cumulative over sessions: what the checkpoint held plus this session's so far.
  const double seconds_before = learner->train_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  const auto stamp_time = [&] {
    learner->set_train_seconds(seconds_before +
                               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  };
  const auto save = [&](const fs::path& path) {
    stamp_time();
    try {
      SaveCheckpoint(path.string(), *learner);
    } catch (const nn::CheckpointError& e) {
      // Only a checkpoint there is can be unchanged: a first checkpoint that fails leaves nothing to resume from.
      const std::string kept = last_good.empty() ? "no earlier checkpoint of this run exists"
                                                 : "the previous checkpoint is unchanged";
      throw CheckpointWriteError(fmt::format("update {}: cannot write checkpoint {} ({}); {}", learner->update(),
                                             path.string(), e.what(), kept));
    }
    if (path == latest) last_good = latest;
  };

  // A quick deterministic check picks the best checkpoint; the final evaluation is the full one. False when a stop
  // request interrupted it (nothing picked). Rank 0 evaluates; the ranks then save the better checkpoint together.
  const auto pick_best = [&]() -> bool {
    bool stopped = false, improved = false;
    if (root) {
      EvalOptions quick;
      quick.episodes = std::min(500, cfg.run.eval_episodes);
      quick.seed = static_cast<uint64_t>(EvalSeed(cfg)) + 1;
      quick.stop_requested = opt.stop_requested;
      const EvalResult q = Evaluate(learner->net(), learner->net().params(), learner->vecnorm(), cfg.env, quick);
      stopped = q.stopped;
      improved = !stopped && Better(q) > best_score;
      if (improved) best_score = Better(q);
    }
    if (FromRoot(comm, stopped)) return false;
    if (FromRoot(comm, improved)) {
      save(best);
      on_root([&] { WriteTextAtomically(best_score_file, fmt::format("{:.17g}\n", best_score)); });
    }
    return true;
  };

  SessionResult result;
  result.out_dir = dir.string();
  if (opt.resume) {
    int64_t pending = -1;
    if (root) {
      if (const auto p = ReadRunNumber<int64_t>(best_pending, "best-pick file")) pending = *p;
    }
    if (FromRoot(comm, pending == learner->update()) && opt.evaluate && !pick_best()) result.stopped = true;
    if (root && !result.stopped) {
      std::error_code ec;
      fs::remove(best_pending, ec);
    }
    // Resumed from update_N or best (no latest): latest is written now, so that the run has one even when nothing
    // is left to train (a finished run's best).
    if (last_good != latest) save(latest);
  }
  int stdout_error = 0;  // the errno of the console table's failed write, when one ended the run
  while (!result.stopped && !learner->Done()) {
    // Recorded before the update so that it lands in the update's row: the RSS after the previous update.
    if (logger) logger->Record("time/rss_mib", RssMib());
    learner->RunUpdate();
    if (opt.after_update_for_test) opt.after_update_for_test(*learner);
    if (comm != nullptr && opt.check_every > 0 && learner->update() % opt.check_every == 0) {
      CheckSameParameters(*comm, *learner);
    }
    double bad_value = 0;
    if (const std::string quantity = NonFiniteQuantity(*learner, &bad_value); !quantity.empty()) {
      const int64_t bad_update = learner->update();
      const bool have_checkpoint = FromRoot(comm, root && !last_good.empty() && fs::exists(last_good)) != 0;
      const auto rollbacks = static_cast<size_t>(FromRoot(comm, root ? static_cast<int64_t>(CountLines(rollback_log)) : 0));
      if (opt.on_nonfinite == NonFinitePolicy::kRollback && have_checkpoint &&
          rollbacks < static_cast<size_t>(std::max(opt.max_rollbacks, 0))) {
        // Rebuild from the last good checkpoint at half the learning rate; config.toml carries the new rate so a
        // later --resume keeps it, and rollbacks.log counts the rollbacks against the cap.
        const double old_lr = cfg.ppo.lr;
        cfg.ppo.lr *= 0.5;
        cfg.ppo.lr_floor *= 0.5;
        ++cfg.ppo.lr_rollbacks;
        logger.reset();
        learner = std::make_unique<Learner>(cfg, comm);
        LoadCheckpoint(last_good.string(), *learner);
        const std::string line = fmt::format(
            "update {}: {} is {}; rolled back to the checkpoint of update {}, ppo.lr {} -> {}", bad_update, quantity,
            bad_value, learner->update(), FormatDouble(old_lr), FormatDouble(cfg.ppo.lr));
        on_root([&] {
          TruncateProgress(progress_csv, log_keys, learner->update());
          logger = std::make_unique<ProgressLogger>(log_keys, progress_csv.string(), true, opt.verbose);
          WriteTextAtomically(dir / "config.toml", ToToml(cfg));
          AppendLine(rollback_log, line);
        });
        learner->set_logger(logger.get());
        if (opt.on_rollback && root) opt.on_rollback(line);
        continue;
      }
      std::string kept = have_checkpoint
                             ? fmt::format("the last good checkpoint {} was kept", last_good.string())
                             : std::string("no checkpoint had been written yet");
      if (opt.on_nonfinite == NonFinitePolicy::kRollback && have_checkpoint) {
        kept += fmt::format(" (no rollback left: {} of {} used)", rollbacks, opt.max_rollbacks);
      }
      throw NonFiniteError(
          fmt::format("update {}: {} is {} (non-finite); training stopped and {}", bad_update, quantity, bad_value, kept));
    }
    const bool periodic = cfg.run.checkpoint_every > 0 && learner->update() % cfg.run.checkpoint_every == 0;
    bool stop = OnAnyRank(comm, opt.stop_requested && opt.stop_requested());
    // The console table could not be written (`--verbose 1 | head -1`): stop at this update, checkpointed like a
    // signal's stop, then report it. Asked of every rank only when the table is printed (verbose is every rank's).
    if (opt.verbose >= 1 && OnAnyRank(comm, logger && logger->stdout_error() != 0)) {
      stdout_error = logger ? logger->stdout_error() : EIO;
      stop = true;
    }
    // best, then update_N, then latest: latest is replaced last, so a kill anywhere before it makes a resume redo
    // this update (identically) and a kill after it leaves nothing to redo.
    if ((periodic || learner->Done()) && opt.evaluate && !pick_best()) {
      // Stopped mid-evaluation: the checkpoints still come first; the resume finishes the pick.
      stop = true;
      on_root([&] { WriteTextAtomically(best_pending, fmt::format("{}\n", learner->update())); });
    }
    if (periodic) save(dir / "checkpoints" / fmt::format("update_{:06d}.safetensors", learner->update()));
    if (periodic || learner->Done() || stop) save(latest);
    if (opt.on_update) opt.on_update(*learner);
    // A stop asked for by on_update itself (a Python callback returning False) ends the run at this update too.
    if (!stop && OnAnyRank(comm, opt.stop_requested && opt.stop_requested())) {
      stop = true;
      if (!periodic && !learner->Done()) save(latest);
    }
    if (stop) {
      result.stopped = true;
      break;
    }
  }
  // The time the last checkpoint holds (every run that trained ends with one), so that what a later resume or sweep
  // reads back from it is exactly what this session reports; a resume of a finished run reports the checkpoint's.
  result.train_seconds = learner->train_seconds();
  result.timesteps = learner->num_timesteps();
  result.split = learner->time_split();
  result.allreduce = learner->allreduce_stats();
  if (!result.stopped && opt.evaluate && root) {
    // Every checkpoint is on disk already, so a stop here loses only the evaluation; a resume redoes it.
    if (EvaluateBoth(learner->net(), learner->vecnorm(), cfg, cfg.run.eval_episodes, true, result.clean,
                     result.study, opt.stop_requested)) {
      WriteTextAtomically(dir / "eval.json",
                          EvalJson(result.clean, result.study,
                                   EvalProvenance{"train", IdentityOf(cfg), learner->num_timesteps()}) +
                              "\n");
    } else {
      result.stopped = true;
      result.clean = result.study = EvalResult{};
    }
  }
  if (root) WriteTextAtomically(dir / "summary.md", SummaryMarkdown(cfg, result, comm));
  if (stdout_error != 0) {
    throw nn::FileWriteError(fmt::format(
        "cannot write to standard output ({}): training stopped after update {}, checkpointed in {}; continue it "
        "with --resume {}",
        std::strerror(stdout_error), learner->update(), latest.string(), dir.string()));
  }
  return result;
}

}  // namespace gridppo::ppo

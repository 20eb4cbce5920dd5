// Run directories: the marker, flock, replace-by-rename (only a whole run), and the one completeness check.
#include "tools/run_dir.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

#include "nn/atomic_file.h"
#include "nn/safetensors.h"
#include "nn/user_file.h"
#include "ppo/trainer.h"

namespace gridppo::tools {
namespace fs = std::filesystem;
namespace {

constexpr const char* kLockFile = ".lock";
constexpr const char* kRunMarkerFile = ".gridppo-run";
constexpr const char* kWriteProbeFile = ".gridppo-write-test";  // ppo/trainer.cc's probe of a writable directory
constexpr const char* kRunMarkerText =
    "gridppo run directory: written by the session that claimed it. gridppo train --force replaces a directory\n"
    "only while it holds this marker and nothing but the files of a run.\n";
constexpr const char* kReplacedTag = ".replaced-";

// The marker, or the atomic writer's temp file of it (a claim being written now, or one a kill cut short).
bool IsMarkerFile(const std::string& name) {
  return name == kRunMarkerFile || name.rfind(std::string(".") + kRunMarkerFile + ".tmp-", 0) == 0;
}

// The files a session writes at the top of a run directory (ppo/trainer.h's layout, the front-end's picture, the
// claim's own files) and the atomic writer's temp files of any of them.
bool IsRunFile(const std::string& name) {
  static const char* const kNames[] = {kLockFile, kRunMarkerFile, kWriteProbeFile, "config.toml", "progress.csv",
                                       "eval.json", "summary.md", "rollbacks.log", "learning_curve.png"};
  for (const char* n : kNames) {
    if (name == n) return true;
  }
  return nn::IsAtomicTempFile(name);
}

// The files of checkpoints/: latest, best, update_NNNNNN, the best score and a pending best pick, and temp files.
bool IsCheckpointDirFile(const std::string& name) {
  if (name == "latest.safetensors" || name == "best.safetensors" || name == "best_score.txt" ||
      name == "best_pending.txt" || nn::IsAtomicTempFile(name)) {
    return true;
  }
  constexpr std::string_view kPrefix = "update_", kSuffix = ".safetensors";
  if (name.size() <= kPrefix.size() + kSuffix.size() || name.rfind(kPrefix, 0) != 0 ||
      name.compare(name.size() - kSuffix.size(), kSuffix.size(), kSuffix) != 0) {
    return false;
  }
  const std::string digits = name.substr(kPrefix.size(), name.size() - kPrefix.size() - kSuffix.size());
  return digits.find_first_not_of("0123456789") == std::string::npos;
}

// A small file of a run (the lock's pid, eval.json) through the one reader of user files: a FIFO or device planted
// under its name is refused, never read (a read would block for ever); "" when it cannot be read whole.
std::string ReadSmallFile(const fs::path& p) {
  try {
    return nn::ReadUserFile(p.string(), std::size_t{1} << 20, "run file");
  } catch (const nn::FileReadError&) {
    return {};
  }
}

// True for a directory a claim may take as new: nothing in it, or only what a claim itself leaves (the marker, a
// .lock holding nothing but a pid, from a gridppo before the marker or a kill right after the lock).
bool IsUnclaimedDir(const std::string& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (IsMarkerFile(name) && fs::is_regular_file(e.symlink_status(ec))) continue;
    if (name == kLockFile && fs::is_regular_file(e.symlink_status(ec)) && e.file_size(ec) <= 20) {
      const std::string pid = ReadSmallFile(e.path());
      if (!pid.empty() && pid.find_first_not_of("0123456789") == std::string::npos) continue;
    }
    return false;
  }
  return !ec;
}

// eval.json's two results (ppo::EvalJson's layout) where it is the run's own final evaluation: written by the
// training, of this run's identity at its final timesteps, with the config's episodes and argmax actions. nullopt
// for anything else (missing, malformed, or an `eval` of the run with other settings), so a sweep evaluates again
// rather than report another protocol's figures.
std::optional<std::pair<ppo::EvalResult, ppo::EvalResult>> ReadEvalJson(const fs::path& p, const ppo::Config& cfg) {
  const nlohmann::json j = nlohmann::json::parse(ReadSmallFile(p), nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("study") || !j["study"].is_object()) return std::nullopt;
  const std::string own =
      ppo::ProvenanceJson(ppo::EvalProvenance{"train", ppo::IdentityOf(cfg), ppo::TrainedTimesteps(cfg)});
  if (!j.contains("provenance") || j["provenance"] != nlohmann::json::parse(own)) return std::nullopt;
  const auto one = [](const nlohmann::json& o) -> std::optional<ppo::EvalResult> {
    const auto num = [&o](const char* k) {
      return o.contains(k) && o[k].is_number() ? o[k].get<double>() : std::numeric_limits<double>::quiet_NaN();
    };
    if (!o.contains("episodes") || !o["episodes"].is_number_integer()) return std::nullopt;
    ppo::EvalResult r;
    r.episodes = o["episodes"].get<int>();
    r.deterministic = o.value("deterministic", true);
    r.study_protocol = o.value("study_protocol", false);
    r.success_rate = num("success_rate");
    r.mean_steps = num("mean_steps");
    r.mean_steps_success = num("mean_steps_success");
    r.mean_return = num("mean_return");
    r.optimality_ratio = num("optimality_ratio");
    r.optimality_ratio_success = num("optimality_ratio_success");
    r.solvable_fraction = num("solvable_fraction");
    r.undefined_fraction = num("undefined_fraction");
    r.study_avg_reward = num("study_avg_reward");
    r.seconds = num("seconds");
    if (r.episodes <= 0) return std::nullopt;
    return r;
  };
  try {
    auto clean = one(j), study = one(j["study"]);
    if (!clean || !study || clean->episodes != cfg.run.eval_episodes || !clean->deterministic) return std::nullopt;
    return std::make_pair(*clean, *study);
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

}  // namespace

RunDirLock::RunDirLock(const std::string& dir) : dir_(dir) {
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  const bool existed = fs::exists(st);
  if (existed && !fs::is_directory(st)) {
    throw std::runtime_error(fmt::format("run directory {} is not a directory", dir));
  }
  // Judged before anything is written: a directory of the user's own gets no lock file and no marker.
  const bool empty = !existed || IsUnclaimedDir(dir);
  if (!empty && !IsRunDir(dir)) {
    throw std::runtime_error(fmt::format(
        "run directory {} is not empty and holds no gridppo run (no {} marker, no config.toml beside checkpoints/): "
        "nothing in it was changed; choose a new or empty directory",
        dir, kRunMarkerFile));
  }
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create output directory {}: {}", dir, ec.message()));
  created_dir_ = !existed;
  // The marker before the lock file: a kill in between leaves a directory that is still recognised as a run (an
  // empty one), never a bare .lock, which is what a user's own directory may hold.
  if (empty && !fs::exists(fs::symlink_status(fs::path(dir) / kRunMarkerFile, ec))) {
    try {
      nn::WriteFileAtomically((fs::path(dir) / kRunMarkerFile).string(), kRunMarkerText);
      created_marker_ = true;
    } catch (const std::exception& e) {
      Release();
      throw std::runtime_error(fmt::format("cannot claim run directory {}: {}", dir, e.what()));
    }
  }
  const std::string path = (fs::path(dir) / kLockFile).string();
  created_lock_ = !fs::exists(fs::symlink_status(path, ec));
  // O_NONBLOCK and the fstat: a FIFO or device planted as .lock is refused, not opened for a blocking read.
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0644);
  if (fd_ < 0) {
    const int err = errno;
    Release();
    throw std::runtime_error(fmt::format("cannot open {}: {}", path, std::strerror(err)));
  }
  struct stat lock_stat {};
  if (::fstat(fd_, &lock_stat) != 0 || !S_ISREG(lock_stat.st_mode)) {
    Release();
    throw std::runtime_error(fmt::format("cannot lock {}: it is not a regular file", path));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const std::string owner = ReadSmallFile(path);
    created_lock_ = false;  // another writer's
    Release();
    if (err == EWOULDBLOCK) {
      throw std::runtime_error(fmt::format("run directory {} is in use by pid {}", dir,
                                           owner.empty() ? std::string("(unknown)") : owner));
    }
    throw std::runtime_error(fmt::format("cannot lock {}: {}", path, std::strerror(err)));
  }
  const std::string pid = std::to_string(::getpid());
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    // The lock holds without the pid; only the message of a second writer would lack it.
  }
}

RunDirLock::~RunDirLock() { Release(); }

void RunDirLock::Release() noexcept {
  // A session that wrote nothing of a run (it was refused, or failed before its config.toml) leaves the directory
  // as it found it; the lock is still held while its own files go.
  if (!dir_.empty() && (created_dir_ || created_marker_ || created_lock_) && IsEmptyRunDir(dir_)) {
    std::error_code ec;
    const fs::path d(dir_);
    if (created_marker_) fs::remove(d / kRunMarkerFile, ec);
    fs::remove(d / "checkpoints", ec);  // only when empty (IsEmptyRunDir): what the session made of it
    if (created_lock_) fs::remove(d / kLockFile, ec);
    if (created_dir_) fs::remove(d, ec);  // only when empty
  }
  if (fd_ >= 0) ::close(fd_);  // releases the flock
  fd_ = -1;
  dir_.clear();
  created_dir_ = created_marker_ = created_lock_ = false;
}

RunDirLock& RunDirLock::operator=(RunDirLock&& o) noexcept {
  if (this != &o) {
    Release();
    fd_ = std::exchange(o.fd_, -1);
    dir_ = std::move(o.dir_);
    o.dir_.clear();
    created_dir_ = std::exchange(o.created_dir_, false);
    created_marker_ = std::exchange(o.created_marker_, false);
    created_lock_ = std::exchange(o.created_lock_, false);
  }
  return *this;
}

bool IsEmptyRunDir(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return true;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    // What a session creates before its config.toml (a kill may land there): nothing of a run's yet.
    const std::string name = e.path().filename().string();
    if (name == kLockFile || IsMarkerFile(name) || name == kWriteProbeFile) continue;
    if (name == "checkpoints" && fs::is_directory(e.symlink_status(ec)) && fs::is_empty(e.path(), ec)) continue;
    return false;
  }
  return true;
}

bool IsRunDir(const std::string& dir) {
  std::error_code ec;
  const fs::path d(dir);
  if (fs::is_regular_file(fs::symlink_status(d / kRunMarkerFile, ec))) return true;
  return fs::is_regular_file(fs::symlink_status(d / "config.toml", ec)) &&
         fs::is_directory(fs::symlink_status(d / "checkpoints", ec));
}

void CheckReplaceable(const std::string& dir) {
  if (!IsRunDir(dir)) {
    throw std::runtime_error(fmt::format(
        "run directory {} is not empty and holds no gridppo run (no {} marker): --force replaces only a run; nothing "
        "in it was changed",
        dir, kRunMarkerFile));
  }
  const fs::path d(dir);
  std::error_code ec;
  const auto refuse = [&dir](const fs::path& p) {
    return std::runtime_error(fmt::format(
        "--force: {} holds {}, which is not a file of a gridppo run: --force replaces only a whole run, and nothing "
        "was changed; move it out of the run directory first",
        dir, p.string()));
  };
  for (const auto& e : fs::directory_iterator(d, ec)) {
    const std::string name = e.path().filename().string();
    const fs::file_status st = e.symlink_status(ec);
    if (name == "checkpoints" && fs::is_directory(st)) {
      for (const auto& c : fs::directory_iterator(e.path(), ec)) {
        if (!IsCheckpointDirFile(c.path().filename().string()) || !fs::is_regular_file(c.symlink_status(ec))) {
          throw refuse(c.path());
        }
      }
      continue;
    }
    if (!IsRunFile(name) || !fs::is_regular_file(st)) throw refuse(e.path());
  }
  if (ec) throw std::runtime_error(fmt::format("--force: cannot list {}: {}", dir, ec.message()));
}

RunDirLock ReplaceRunDir(const std::string& dir, RunDirLock old_lock) {
  CheckReplaceable(dir);
  const fs::path d = fs::path(dir).lexically_normal();
  const fs::path path = d.filename().empty() ? d.parent_path() : d;
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::string prefix(1, '.');  // (not "." + name: gcc 12 warns falsely on that, -Wrestrict)
  prefix += path.filename().string();
  prefix += kReplacedTag;
  std::error_code ec;
  // Leftovers of a replacement a kill interrupted: old runs whose replacement had already begun (a directory of
  // that name that is no run is left alone).
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    if (e.path().filename().string().rfind(prefix, 0) == 0 && IsRunDir(e.path().string())) {
      fs::remove_all(e.path(), ec);
    }
  }
  const fs::path aside = parent / (prefix + std::to_string(::getpid()));
  // The old run goes aside whole: nothing of the old claim is taken back from the path, which names the new one next.
  old_lock.KeepDirectory();
  fs::rename(path, aside, ec);
  if (ec) throw std::runtime_error(fmt::format("--force: cannot move {} aside: {}", dir, ec.message()));
  RunDirLock lock(path.string());
  old_lock = RunDirLock();
  fs::remove_all(aside, ec);
  if (ec) throw std::runtime_error(fmt::format("--force: cannot remove the old run {}: {}", aside.string(), ec.message()));
  return lock;
}

RunStatus RunDirStatus(const std::string& dir, const ppo::Config& cfg) {
  RunStatus st;
  if (IsEmptyRunDir(dir)) return st;
  const fs::path d(dir);
  const fs::path config_toml = d / "config.toml";
  const ppo::RunIdentity own = ppo::IdentityOf(cfg);
  std::error_code ec;
  if (!fs::exists(config_toml, ec)) {
    throw std::runtime_error(fmt::format("{} is not empty and holds no run (no config.toml); remove it or choose "
                                         "another output directory",
                                         dir));
  }
  const ppo::RunIdentity stored = ppo::IdentityOf(ppo::LoadConfig("", config_toml.string(), {}));
  if (stored != own) {
    throw std::runtime_error(fmt::format("{} holds another run ({}) than this one ({}); remove it or choose another "
                                         "output directory",
                                         dir, ppo::Describe(stored), ppo::Describe(own)));
  }
  // latest, or the newest whole checkpoint when a kill came before the first latest (ppo::ResumeCheckpoint).
  const std::string latest = ppo::ResumeCheckpoint(dir);
  if (latest.empty()) {
    st.state = RunState::kStarted;
    return st;
  }
  st.checkpoint = ppo::ReadCheckpointProgress(latest);
  if (st.checkpoint->identity != own) {
    throw std::runtime_error(fmt::format("{} is another run's checkpoint ({}) than this one ({}); remove {} or "
                                         "choose another output directory",
                                         latest, ppo::Describe(st.checkpoint->identity),
                                         ppo::Describe(own), dir));
  }
  st.state = RunState::kResumable;
  if (st.checkpoint->timesteps == ppo::TrainedTimesteps(cfg)) {
    if (auto eval = ReadEvalJson(d / "eval.json", cfg)) {
      st.state = RunState::kComplete;
      st.clean = eval->first;
      st.study = eval->second;
    }
  }
  return st;
}

}  // namespace gridppo::tools

// Run directories: flock, replace-by-rename, and the one completeness check.
#include "tools/run_dir.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "nn/safetensors.h"
#include "ppo/trainer.h"

namespace gridppo::tools {
namespace fs = std::filesystem;
namespace {

constexpr const char* kLockFile = ".lock";
constexpr const char* kReplacedTag = ".replaced-";

std::string ReadSmallFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// eval.json's two results (ppo::EvalJson's layout); nullopt for a missing or malformed file.
std::optional<std::pair<ppo::EvalResult, ppo::EvalResult>> ReadEvalJson(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec) || fs::file_size(p, ec) > (1u << 20)) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(ReadSmallFile(p), nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("study") || !j["study"].is_object()) return std::nullopt;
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
    if (!clean || !study) return std::nullopt;
    return std::make_pair(*clean, *study);
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

}  // namespace

RunDirLock::RunDirLock(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create output directory {}: {}", dir, ec.message()));
  const std::string path = (fs::path(dir) / kLockFile).string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(fmt::format("cannot open {}: {}", path, std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const std::string owner = ReadSmallFile(path);
    ::close(fd_);
    fd_ = -1;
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

RunDirLock::~RunDirLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

RunDirLock& RunDirLock::operator=(RunDirLock&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

bool IsEmptyRunDir(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return true;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    // What a session creates before its config.toml (a kill may land there): nothing of a run's yet.
    const std::string name = e.path().filename().string();
    if (name == kLockFile || name == ".gridppo-write-test") continue;
    if (name == "checkpoints" && fs::is_empty(e.path(), ec)) continue;
    return false;
  }
  return true;
}

RunDirLock ReplaceRunDir(const std::string& dir, RunDirLock old_lock) {
  const fs::path d = fs::path(dir).lexically_normal();
  const fs::path path = d.filename().empty() ? d.parent_path() : d;
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::string prefix(1, '.');  // (not "." + name: gcc 12 warns falsely on that, -Wrestrict)
  prefix += path.filename().string();
  prefix += kReplacedTag;
  std::error_code ec;
  // Leftovers of a replacement a kill interrupted: old runs whose replacement had already begun.
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    if (e.path().filename().string().rfind(prefix, 0) == 0) fs::remove_all(e.path(), ec);
  }
  const fs::path aside = parent / (prefix + std::to_string(::getpid()));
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
    if (auto eval = ReadEvalJson(d / "eval.json")) {
      st.state = RunState::kComplete;
      st.clean = eval->first;
      st.study = eval->second;
    }
  }
  return st;
}

}  // namespace gridppo::tools

// The sidecar: one line per file, "<FNV-1a 64 of its bytes, 16 hex digits> <name>", read and written whole.
#include "tools/sweep_outputs.h"

#include <fmt/format.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "nn/user_file.h"
#include "ppo/checkpoint.h"
#include "ppo/trainer.h"

namespace gridppo::tools {
namespace fs = std::filesystem;
namespace {

constexpr const char* kSweepSidecar = ".gridppo-outputs";

std::string SweepOutputHash(const std::string& bytes) {
  return fmt::format("{:016x}", ppo::Fnv1a64(std::span<const unsigned char>(
                                    reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size())));
}

// name -> hash of what a sweep last wrote there; empty when there is no sidecar (a line that is not ours is skipped:
// its file then counts as the user's, the safe side).
std::map<std::string, std::string> ReadSweepSidecar(const fs::path& path) {
  std::map<std::string, std::string> written;
  const auto text = nn::ReadUserFileIfPresent(path.string(), nn::kMaxRunNoteBytes, "sweep output list");
  if (!text) return written;
  std::istringstream in(*text);
  for (std::string line; std::getline(in, line);) {
    if (line.size() > 17 && line[16] == ' ') written[line.substr(17)] = line.substr(0, 16);
  }
  return written;
}

}  // namespace

SweepOutputs::SweepOutputs(std::string dir, std::vector<std::string> names)
    : dir_(std::move(dir)), names_(std::move(names)) {}

std::string SweepOutputs::PathOf(const std::string& name) const { return (fs::path(dir_) / name).string(); }

void SweepOutputs::Check() const {
  for (const std::string& name : names_) CheckOne(name);
}

void SweepOutputs::CheckOne(const std::string& name) const {
  const std::string path = PathOf(name);
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(path, ec))) return;
  const auto written = ReadSweepSidecar(fs::path(dir_) / kSweepSidecar);
  const auto it = written.find(name);
  std::string bytes;
  try {
    bytes = nn::ReadUserFile(path, nn::kMaxRunLogBytes, "output file");
  } catch (const nn::FileReadError& e) {
    throw std::runtime_error(fmt::format("{}; it is not a file this command wrote, so it is not replaced: move it away "
                                         "or choose another --out",
                                         e.what()));
  }
  if (it == written.end() || it->second != SweepOutputHash(bytes)) {
    throw std::runtime_error(fmt::format(
        "{} exists and is not the file a gridppo sweep wrote there ({}): it is not replaced; move it away or choose "
        "another --out",
        path, it == written.end() ? "not in " + (fs::path(dir_) / kSweepSidecar).string() : "changed since"));
  }
}

void SweepOutputs::Write(const std::string& name, const std::string& bytes) {
  CheckOne(name);
  ppo::WriteRunFile(PathOf(name), bytes);
  RecordBytes(name, bytes);
}

void SweepOutputs::Record(const std::string& name) {
  RecordBytes(name, nn::ReadUserFile(PathOf(name), nn::kMaxRunLogBytes, "output file"));
}

void SweepOutputs::RecordBytes(const std::string& name, const std::string& bytes) {
  const fs::path sidecar = fs::path(dir_) / kSweepSidecar;
  auto written = ReadSweepSidecar(sidecar);
  written[name] = SweepOutputHash(bytes);
  std::string text;
  for (const auto& [n, h] : written) text += h + " " + n + "\n";
  ppo::WriteRunFile(sidecar.string(), text);
}

}  // namespace gridppo::tools

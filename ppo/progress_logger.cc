// progress.csv rows and SB3-style console tables from the values one update recorded.
#include "ppo/progress_logger.h"

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>

namespace gridppo::ppo {

void EpisodeInfoBuffer::Add(double episode_return, int length) {
  if (returns_.size() == kCapacity) {
    returns_.pop_front();
    lengths_.pop_front();
  }
  returns_.push_back(episode_return);
  lengths_.push_back(length);
}

double EpisodeInfoBuffer::MeanReturn() const {
  if (returns_.empty()) return std::nan("");
  return std::accumulate(returns_.begin(), returns_.end(), 0.0) / static_cast<double>(returns_.size());
}

double EpisodeInfoBuffer::MeanLength() const {
  if (lengths_.empty()) return std::nan("");
  return std::accumulate(lengths_.begin(), lengths_.end(), 0.0) / static_cast<double>(lengths_.size());
}

void EpisodeInfoBuffer::Clear() {
  returns_.clear();
  lengths_.clear();
}

namespace {
// SB3 prints floats with "%.3g" and integers as they are.
std::string FormatValue(double v) {
  char buf[64];
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v));
  } else {
    std::snprintf(buf, sizeof buf, "%.3g", v);
  }
  return buf;
}

std::string CsvValue(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
}  // namespace

ProgressLogger::ProgressLogger(std::vector<std::string> keys, const std::string& csv_path, bool append, int verbose)
    : keys_(std::move(keys)), verbose_(verbose) {
  if (csv_path.empty()) return;
  csv_ = std::fopen(csv_path.c_str(), append ? "a" : "w");
  if (csv_ == nullptr) {
    throw std::runtime_error("cannot open " + csv_path + " for writing: " + std::strerror(errno));
  }
  if (!append || std::ftell(csv_) == 0) {
    for (size_t i = 0; i < keys_.size(); ++i) std::fprintf(csv_, "%s%s", i ? "," : "", keys_[i].c_str());
    std::fputc('\n', csv_);
    std::fflush(csv_);
  }
}

ProgressLogger::~ProgressLogger() {
  if (csv_ != nullptr) std::fclose(csv_);
}

void ProgressLogger::Record(const std::string& key, double value) {
  assert(std::find(keys_.begin(), keys_.end(), key) != keys_.end() && "key missing from the logger's key list");
  values_[key] = value;
}

std::optional<double> ProgressLogger::Get(const std::string& key) const {
  auto it = values_.find(key);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

void ProgressLogger::Dump() {
  if (csv_ != nullptr) {
    std::string row;
    for (size_t i = 0; i < keys_.size(); ++i) {
      if (i) row += ',';
      auto it = values_.find(keys_[i]);
      if (it != values_.end()) row += CsvValue(it->second);
    }
    row += '\n';
    if (std::fputs(row.c_str(), csv_) < 0 || std::fflush(csv_) != 0) {
      throw std::runtime_error(std::string("cannot write progress.csv: ") + std::strerror(errno));
    }
  }
  if (verbose_ >= 1 && stdout_error_ == 0) {
    const std::string table = FormatTable(values_);
    errno = 0;
    if (std::fputs(table.c_str(), stdout) < 0 || std::fflush(stdout) != 0) stdout_error_ = errno != 0 ? errno : EIO;
  }
  values_.clear();
}

std::string ProgressLogger::FormatTable(const std::map<std::string, double>& values) {
  // Group "section/name" keys under "section/" headers, sorted, as SB3's HumanOutputFormat does.
  std::vector<std::pair<std::string, std::string>> lines;
  std::string section;
  for (const auto& [key, value] : values) {
    const size_t slash = key.find('/');
    const std::string sec = slash == std::string::npos ? "" : key.substr(0, slash + 1);
    if (sec != section && !sec.empty()) lines.emplace_back(sec, "");
    section = sec;
    lines.emplace_back((sec.empty() ? "" : "   ") + key.substr(slash == std::string::npos ? 0 : slash + 1),
                       FormatValue(value));
  }
  size_t kw = 0, vw = 0;
  for (const auto& [k, v] : lines) kw = std::max(kw, k.size()), vw = std::max(vw, v.size());
  const std::string dashes(kw + vw + 7, '-');
  std::string out = dashes + "\n";
  for (const auto& [k, v] : lines) {
    out += "| " + k + std::string(kw - k.size(), ' ') + " | " + v + std::string(vw - v.size(), ' ') + " |\n";
  }
  out += dashes + "\n";
  return out;
}

}  // namespace gridppo::ppo

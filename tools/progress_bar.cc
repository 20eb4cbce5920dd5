// ProgressBar: carriage-return redraws on a TTY, one line per 10% (or 10 s) elsewhere.
#include "tools/progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace gridppo::tools {

ProgressBar::ProgressBar(std::string label, int64_t total, std::string unit, bool quiet, int64_t start)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total > 0 ? total : 1),
      start_done_(start),
      done_(start),
      quiet_(quiet),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

ProgressBar::~ProgressBar() {
  if (!finished_ && !quiet_ && tty_) std::fputc('\n', stderr);
}

std::string ProgressBar::FormatDuration(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600) {
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%02ld:%02ld", t / 60, t % 60);
  }
  return buf;
}

std::string ProgressBar::FormatRate(double r) {
  char buf[32];
  if (r >= 1e6) {
    std::snprintf(buf, sizeof buf, "%.2fM", r / 1e6);
  } else if (r >= 1e3) {
    std::snprintf(buf, sizeof buf, "%.1fk", r / 1e3);
  } else {
    std::snprintf(buf, sizeof buf, "%.1f", r);
  }
  return buf;
}

void ProgressBar::Update(int64_t done, const std::string& note) {
  std::lock_guard<std::mutex> lock(mu_);
  done_ = done;
  Print(done, note, false);
}

void ProgressBar::Finish(const std::string& note) {
  std::lock_guard<std::mutex> lock(mu_);
  if (finished_) return;
  finished_ = true;
  // Without a terminal, the 100% line an Update already printed is not printed again (a stopped run's last line is:
  // it says where the run stopped).
  if (!tty_ && printed_done_ == done_ && done_ >= total_ && note.empty()) return;
  Print(done_, note, true);
}

void ProgressBar::Print(int64_t done, const std::string& note, bool final) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double frac = std::min(1.0, static_cast<double>(done) / static_cast<double>(total_));
  const int percent = static_cast<int>(frac * 100);
  const double rate = elapsed > 0 ? static_cast<double>(std::max<int64_t>(done - start_done_, 0)) / elapsed : 0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : NAN;
  const bool complete = done >= total_;
  const std::string eta_text = final ? (complete ? "00:00" : "stopped") : FormatDuration(eta);
  if (!tty_) {
    // Plain lines: every 10% or 10 s, and at the end.
    const bool step = percent / 10 != last_percent_ / 10;
    if (!final && !step && now - last_print_ < std::chrono::seconds(10)) return;
    std::fprintf(stderr, "%s: %3d%% %s %s/s elapsed %s ETA %s%s%s\n", label_.c_str(), percent, FormatRate(rate).c_str(),
                 unit_.c_str(), FormatDuration(elapsed).c_str(), eta_text.c_str(),
                 note.empty() ? "" : " ", note.c_str());
  } else {
    if (!final && now - last_print_ < std::chrono::milliseconds(100) && percent == last_percent_) return;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(frac * kWidth);
    std::string bar(filled, '#');
    bar += std::string(kWidth - filled, '.');
    std::fprintf(stderr, "\r%s [%s] %3d%% %s %s/s ETA %s%s%s\033[K%s", label_.c_str(), bar.c_str(), percent,
                 FormatRate(rate).c_str(), unit_.c_str(), eta_text.c_str(),
                 note.empty() ? "" : " ", note.c_str(), final ? "\n" : "");
  }
  std::fflush(stderr);
  last_percent_ = percent;
  last_print_ = now;
  printed_done_ = done;
}

}  // namespace gridppo::tools

// ProgressToKeep: one pass over the lines, checking each row up to the checkpoint's update.
#include "ppo/progress_csv.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>

namespace gridppo::ppo {
namespace {

bool IsNumber(std::string_view cell) {
  if (cell.empty() || cell.size() > 64 || cell.front() == ' ') return false;
  const std::string s(cell);
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

// A short, printable rendering of a cell or line for a message.
std::string Shown(std::string_view s) {
  std::string out;
  for (char c : s.substr(0, 60)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  return s.size() > 60 ? out + "..." : out;
}

}  // namespace

std::vector<std::string_view> SplitCsvCells(std::string_view line) {
  std::vector<std::string_view> cells;
  for (size_t start = 0;;) {
    const size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) return cells;
    start = comma + 1;
  }
}

std::string ProgressToKeep(std::string_view text, const std::vector<std::string>& columns, std::int64_t update,
                           const std::string& name) {
  const size_t header_end = text.find('\n');
  if (header_end == std::string_view::npos) return "";  // empty, or a header cut short: the logger writes a new one
  const auto refuse = [&name](size_t line, const std::string& why) {
    return ProgressCsvError(fmt::format(
        "{} line {}: {}; a resume appends only to this run's own rows in order (restore the file, or move it aside "
        "to resume with a new one)",
        name, line, why));
  };
  const std::vector<std::string_view> header = SplitCsvCells(text.substr(0, header_end));
  for (size_t c = 0; c < std::max(header.size(), columns.size()); ++c) {
    const std::string_view got = c < header.size() ? header[c] : std::string_view("(none)");
    const std::string_view want = c < columns.size() ? std::string_view(columns[c]) : std::string_view("(none)");
    if (got != want) {
      throw refuse(1, fmt::format("the header is not this run's: column {} is '{}', expected '{}'", c + 1,
                                  Shown(got), want));
    }
  }
  const size_t iter_col = static_cast<size_t>(
      std::find(columns.begin(), columns.end(), "time/iterations") - columns.begin());
  size_t pos = header_end + 1;
  std::int64_t rows = 0;
  for (size_t line = 2; rows < update; ++line) {
    const size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) {
      throw refuse(line, fmt::format("the file ends after the row of update {}, but the checkpoint is at update {}",
                                     rows, update));
    }
    const std::string_view row = text.substr(pos, end - pos);
    const std::vector<std::string_view> cells = SplitCsvCells(row);
    if (cells.size() != columns.size()) {
      throw refuse(line, fmt::format("the row has {} cells, expected {} ('{}')", cells.size(), columns.size(),
                                     Shown(row)));
    }
    for (size_t c = 0; c < cells.size(); ++c) {
      if (!cells[c].empty() && !IsNumber(cells[c])) {
        throw refuse(line, fmt::format("{} is '{}', not a number", columns[c], Shown(cells[c])));
      }
    }
    const std::string want = std::to_string(rows + 1);
    if (iter_col >= cells.size() || cells[iter_col] != want) {
      throw refuse(line, fmt::format("time/iterations is '{}', expected {} (rows out of order or missing)",
                                     iter_col < cells.size() ? Shown(cells[iter_col]) : "", want));
    }
    ++rows;
    pos = end + 1;
  }
  return std::string(text.substr(0, pos));
}

}  // namespace gridppo::ppo

// The validators run on the flag's text before CLI11 converts it, so the message can quote what was typed.
#include "tools/numeric_flags.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>
#include <system_error>

namespace gridppo::tools {
namespace {

template <typename T>
bool ParseWhole(const std::string& text, T& out) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') ++begin;  // from_chars takes '-' but not '+'
  const auto [ptr, ec] = std::from_chars(begin, end, out);
  return ec == std::errc() && ptr == end && begin != end;
}

bool ParseFinite(const std::string& text, double& out) {
  if (text.empty()) return false;
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(out);
}

}  // namespace

CLI::Validator IntegerIn(std::int64_t lo, std::int64_t hi) {
  const std::string rule = fmt::format("must be an integer in [{}, {}]", lo, hi);
  return CLI::Validator(
      [lo, hi, rule](std::string& text) -> std::string {
        std::int64_t v = 0;
        if (!ParseWhole(text, v) || v < lo || v > hi) return fmt::format("{} (got {})", rule, text);
        return {};
      },
      fmt::format("[{}, {}]", lo, hi));
}

CLI::Validator UnsignedUpTo(std::uint64_t hi) {
  const std::string rule = fmt::format("must be an integer in [0, {}]", hi);
  return CLI::Validator(
      [hi, rule](std::string& text) -> std::string {
        std::uint64_t v = 0;
        if (!text.empty() && text[0] == '-') return fmt::format("{} (got {})", rule, text);
        if (!ParseWhole(text, v) || v > hi) return fmt::format("{} (got {})", rule, text);
        return {};
      },
      fmt::format("[0, {}]", hi));
}

CLI::Validator FiniteAbove(double lo, double hi) {
  const std::string rule = fmt::format("must be a finite number in ({}, {}]", lo, hi);
  return CLI::Validator(
      [lo, hi, rule](std::string& text) -> std::string {
        double v = 0;
        if (!ParseFinite(text, v) || !(v > lo) || !(v <= hi)) return fmt::format("{} (got {})", rule, text);
        return {};
      },
      fmt::format("({}, {}]", lo, hi));
}

CLI::Validator FiniteIn(double lo, double hi) {
  const std::string rule = fmt::format("must be a finite number in [{}, {}]", lo, hi);
  return CLI::Validator(
      [lo, hi, rule](std::string& text) -> std::string {
        double v = 0;
        if (!ParseFinite(text, v) || !(v >= lo) || !(v <= hi)) return fmt::format("{} (got {})", rule, text);
        return {};
      },
      fmt::format("[{}, {}]", lo, hi));
}

}  // namespace gridppo::tools

// Numeric command-line flags: the text as typed -> an exact parse (no clamping of 99999999999999999999, no wrap of
// -1 into an unsigned) -> a range check -> CLI11's error "--flag: <the rule> (got <the text as typed>)", exit 2.
// Every numeric flag of every subcommand is bounded through these, so none is clamped or wraps silently.
//
//   cmd->add_option("--episodes", episodes, "...")->check(IntegerIn(1, 100));
//   cmd->add_option("--seconds", seconds, "...")->check(FiniteAbove(0, 3600));
//
// Threading: main thread only (CLI parsing).
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <limits>

namespace gridppo::tools {

// A whole number in [lo, hi], read exactly from the text (decimal, optional sign).
CLI::Validator IntegerIn(std::int64_t lo, std::int64_t hi);
// A whole number in [0, hi] for an unsigned flag; "-1" is refused, not read as 2^64 - 1.
CLI::Validator UnsignedUpTo(std::uint64_t hi = std::numeric_limits<std::uint64_t>::max());
// A finite number in (lo, hi]: inf, nan and values outside are refused.
CLI::Validator FiniteAbove(double lo, double hi);
// A finite number in [lo, hi].
CLI::Validator FiniteIn(double lo, double hi);

}  // namespace gridppo::tools

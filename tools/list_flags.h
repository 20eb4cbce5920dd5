// Comma-separated list flags (--phases, --groups, --tasks): the flag's one text as typed -> its entries, each
// non-empty -> the caller's vector; an empty entry is CLI11's error "--flag: ... (got TEXT)", exit 2.
//
// Why not CLI11's delimiter(','): it drops empty pieces, so a text of only commas left the option without a value,
// and CLI11 took the next argument for it: `reproduce --phases , --seeds 1` ran a phase named "--seeds".
//
// Threading: main thread only (CLI parsing).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace gridppo::tools {

// Adds `name` taking one text; list keeps its contents as the default (shown in --help) unless the flag is given.
CLI::Option* AddListOption(CLI::App& cmd, const std::string& name, std::vector<std::string>& list,
                           const std::string& help);

}  // namespace gridppo::tools

// Flags that name something (a file, a directory, a preset, a phase): the text as typed -> refused when empty, with
// CLI11's error "--flag: must name <what> (got '')", exit 2. An empty value would otherwise read as "no flag" (a
// default file name, the current directory) and a command would write where the user never asked.
//
//   cmd->add_option("--out", out, "...")->check(NonEmpty("a directory"));
//
// On a list flag (--phases a,b) the check runs on each item, so `--phases ''` and `--phases a,,b` are refused too.
// Threading: main thread only (CLI parsing).
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace gridppo::tools {

CLI::Validator NonEmpty(const std::string& what);

}  // namespace gridppo::tools

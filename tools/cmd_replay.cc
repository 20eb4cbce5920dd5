// `gridppo replay`: trace file -> nn::ReadUserFile -> ParseTraces (all lines checked first) -> RunTrace per line -> FormatTrace ->
// stdout, one line per trace, so the output can be diffed field by field against the input.
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include "engine/trace.h"
#include "nn/user_file.h"
#include "tools/commands.h"

namespace gridppo::tools {

void RegisterReplay(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("replay", "Replay traces (walls + actions) on the engine and print its trace");
  cmd->add_option("traces", *path,
                  "JSONL trace file (golden format: id, walls, actions; or a Minigrid task's env_id, grid, agent start, "
                  "max_steps, actions)")
      ->required();
  cmd->footer(
      "Each output line keeps the input's id, kind, see_through_walls, walls, actions and seeds; steps are computed\n"
      "by the engine. A Minigrid task trace keeps every header field and gains \"carrying\" per step. Bad input\n"
      "exits 2 with the line and field.\n\n"
      "Example:\n  gridppo replay ../shared/golden/public.jsonl > engine.jsonl && cmp engine.jsonl "
      "../shared/golden/public.jsonl\n"
      "  gridppo replay ../shared/golden_more/MiniGrid-DoorKey-8x8-v0_public.jsonl");
  cmd->callback([path] {
    std::istringstream text(nn::ReadUserFile(*path, nn::kMaxTraceBytes, "trace file"));
    std::vector<engine::Trace> traces = engine::ParseTraces(text);
    if (traces.empty()) throw engine::TraceError("trace file '" + *path + "' holds no trace (every line is blank)");
    for (engine::Trace& t : traces) {
      t.steps = engine::RunTrace(t);
      const std::string line = engine::FormatTrace(t);
      std::fwrite(line.data(), 1, line.size(), stdout);
      std::fputc('\n', stdout);
    }
    std::fflush(stdout);
  });
}

}  // namespace gridppo::tools

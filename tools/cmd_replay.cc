// `gridppo replay`: trace file (gzipped or not) -> nn::ReadUserText -> ParseTraces (all lines checked first) -> per line ReplaySteps
// -> TraceWriter -> stdout in 64 KiB chunks, one line per trace, so the output can be diffed field by field against
// the input. The output is streamed step by step: its memory is one step's and a chunk, whatever the trace's length
// (a trace's input, its actions, is held as one byte per action).
#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "engine/trace.h"
#include "nn/user_file.h"
#include "ppo/doing.h"
#include "tools/commands.h"

namespace gridppo::tools {

void RegisterReplay(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("replay", "Replay traces (walls + actions) on the engine and print its trace");
  cmd->add_option("traces", *path,
                  "JSONL trace file, or gzipped JSONL (golden format: id, walls, actions; or a Minigrid task's env_id, "
                  "grid, agent start, max_steps, actions, and for the suite objects and env_extras)")
      ->required();
  cmd->footer(
      "Each output line keeps the input's id, kind, see_through_walls, walls, actions and seeds; steps are computed\n"
      "by the engine. A Minigrid task trace keeps every header field and gains \"carrying\" per step (and\n"
      "\"carrying_contains\" while a box is carried; Dynamic-Obstacles' \"obstacles\", which a trace with steps\n"
      "gives the replay in place of the env's own draws). Bad input exits 2 with the line and field.\n\n"
      "Example:\n  gridppo replay ../shared/golden/public.jsonl > engine.jsonl && cmp engine.jsonl "
      "../shared/golden/public.jsonl\n"
      "  gridppo replay ../shared/golden_more/MiniGrid-DoorKey-8x8-v0_public.jsonl\n"
      "  gridppo replay ../shared/golden_suite/MiniGrid-KeyCorridorS3R1-v0_public.jsonl.gz");
  cmd->callback([path] {
    std::vector<engine::Trace> traces;
    {
      // A trace near the size limit can outgrow a memory limit: main's message then names the file.
      ppo::Doing doing("reading trace file '" + *path + "'");
      std::istringstream text(nn::ReadUserText(*path, nn::kMaxTraceBytes, "trace file"));
      traces = engine::ParseTraces(text);
    }
    if (traces.empty()) throw engine::TraceError("trace file '" + *path + "' holds no trace (every line is blank)");
    const auto out = [](std::string_view piece) {
      if (std::fwrite(piece.data(), 1, piece.size(), stdout) != piece.size()) {
        throw std::runtime_error(fmt::format("cannot write to standard output ({})", std::strerror(errno)));
      }
    };
    for (engine::Trace& t : traces) {
      ppo::Doing doing("replaying trace '" + t.id + "' of trace file '" + *path + "'");
      engine::TraceWriter line(t, out);
      engine::ReplaySteps(t, [&](const engine::TraceStep& s) { line.Step(s); });
      line.End();
      out("\n");
      t = engine::Trace{};  // each trace's memory goes as soon as it is written
    }
  });
}

}  // namespace gridppo::tools

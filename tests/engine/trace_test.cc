// Trace parsing: every bad-input rule gives its exact line + field message.
#include "engine/trace.h"

#include <gtest/gtest.h>

#include <sstream>

namespace gridppo::engine {
namespace {

std::string ErrorOf(const std::string& text) {
  std::istringstream in(text);
  try {
    ParseTraces(in);
  } catch (const TraceError& e) {
    return e.what();
  }
  return "no error";
}

const std::string kGood = R"({"id":"t","walls":[[2,3]],"actions":[0,1,2]})";

TEST(Trace, MinimalLineParses) {
  std::istringstream in(kGood + "\n\n" + kGood + "\n");
  const auto traces = ParseTraces(in);
  ASSERT_EQ(traces.size(), 2u);
  EXPECT_EQ(traces[0].id, "t");
  EXPECT_EQ(traces[0].walls, (std::vector<std::pair<int, int>>{{2, 3}}));
  EXPECT_EQ(traces[0].actions, (std::vector<uint8_t>{0, 1, 2}));
  EXPECT_FALSE(traces[0].see_through_walls.has_value());
  EXPECT_EQ(RunTrace(traces[0]).size(), 4u);
}

TEST(Trace, BadInputNamesLineAndField) {
  EXPECT_EQ(ErrorOf(kGood + "\n" + kGood + "\n" + R"({"id":"x","walls":[[1,2],[3,3],[9,4]],"actions":[]})"),
            "line 3: walls[2] = [9, 4] is outside 1..8");
  EXPECT_EQ(ErrorOf(R"({"id":"x","walls":[[0,4]],"actions":[]})"), "line 1: walls[0] = [0, 4] is outside 1..8");
  EXPECT_EQ(ErrorOf("\n\n\n" + std::string(R"({"id":"x","walls":[[1,1]],"actions":[]})")),
            "line 4: walls[0] = [1, 1] is on the start");
  EXPECT_EQ(ErrorOf(R"({"id":"x","walls":[[2,2],[8,8]],"actions":[]})"), "line 1: walls[1] = [8, 8] is on the goal");
  EXPECT_EQ(ErrorOf(kGood + "\n" + kGood + "\n" + kGood + "\n" + kGood + "\n" +
                    R"({"id":"x","walls":[],"actions":[0,1,2,3,4,5,6,9]})"),
            "line 5: actions[7] = 9 is outside 0..6");
  EXPECT_EQ(ErrorOf(R"({"id":"x","walls":[],"actions":[-1]})"), "line 1: actions[0] = -1 is outside 0..6");
  EXPECT_EQ(ErrorOf(R"({"id":"x","walls":[],"actions":["2"]})"), "line 1: actions[0] = \"2\" is not an integer");
  EXPECT_EQ(ErrorOf(R"({"id":"x","walls":[[2]],"actions":[]})"),
            "line 1: walls[0] = [2] must be a pair of integers [x, y]");
  EXPECT_EQ(ErrorOf(R"({"id":"x","actions":[]})"), "line 1: missing field \"walls\"");
  EXPECT_EQ(ErrorOf(R"({"id":"x","walls":[]})"), "line 1: missing field \"actions\"");
  EXPECT_EQ(ErrorOf(R"({"walls":[],"actions":[]})"), "line 1: missing field \"id\"");
  EXPECT_EQ(ErrorOf(R"({"id":"x","see_through_walls":"no","walls":[],"actions":[]})"),
            "line 1: see_through_walls = \"no\" must be true or false");
  EXPECT_EQ(ErrorOf(R"([1, 2])"), "line 1: malformed JSON: a trace must be an object");
}

TEST(Trace, MalformedJsonNamesTheLine) {
  const std::string msg = ErrorOf(kGood + "\n" + R"({"id":"x","walls":[[2,3],"actions":[]})");
  EXPECT_EQ(msg.rfind("line 2: malformed JSON: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("parse error"), std::string::npos) << msg;
}

}  // namespace
}  // namespace gridppo::engine

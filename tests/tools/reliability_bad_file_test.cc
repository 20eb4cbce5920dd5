// Reliability: the trace, config and checkpoint parsers fed malformed input (and the fuzzers' regressions)
// give typed errors with clear messages, never a crash.
#include "reliability_support.h"

namespace gridppo::reliability_test {
namespace {

// ---------------------------------------------------------------------------------------------------------------
// Bad files: typed errors with clear messages, never a crash.

template <typename E, typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "(no error)";
}

std::string TraceError(const std::string& line) {
  return ErrorOf<gridppo::engine::TraceError>([&] { (void)gridppo::engine::ParseTraceLine(line, 7); });
}

TEST(ReliabilityBadFileTest, TraceParserRejectsMalformedLines) {
  const std::string good = R"({"id":"t","walls":[[2,3]],"actions":[2,2,1]})";
  ASSERT_NO_THROW(gridppo::engine::ParseTraceLine(good, 1));
  for (size_t n : {size_t{1}, size_t{10}, good.size() - 1}) {
    EXPECT_EQ(TraceError(good.substr(0, n)).rfind("line 7: malformed JSON: ", 0), 0u) << n;
  }
  EXPECT_EQ(TraceError("{\"id\":\"\xff\xfe\",\"walls\":[],\"actions\":[]}").rfind("line 7: malformed JSON: ", 0), 0u);
  EXPECT_EQ(TraceError(std::string(100000, '[')), "line 7: malformed JSON: nested deeper than 32 levels");
  // Deep but well-formed: parses without recursion, but printing it (error message, "seeds") would recurse.
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  EXPECT_EQ(TraceError(R"({"id":"t","walls":[)" + deep + R"(],"actions":[]})"),
            "line 7: malformed JSON: nested deeper than 32 levels");
  EXPECT_EQ(TraceError(R"({"id":"t","walls":[],"actions":[],"seeds":)" + deep + "}"),
            "line 7: malformed JSON: nested deeper than 32 levels");
  EXPECT_EQ(TraceError(R"({"id":"t","walls":[[99999999999999999999,1]],"actions":[]})"),
            "line 7: walls[0] = [1e+20,1] must be a pair of integers [x, y]");
  EXPECT_EQ(TraceError(R"({"id":"t","walls":[],"actions":[7]})"), "line 7: actions[0] = 7 is outside 0..6");
  EXPECT_EQ(TraceError(R"({"id":"t","walls":[],"actions":[],"steps":[{"obs":[1]}]})"),
            "line 7: steps[0].obs must be an array of 147 integers");
  // A brace inside a string does not count as nesting.
  EXPECT_NO_THROW(gridppo::engine::ParseTraceLine(
      R"({"id":")" + std::string(100, '[') + R"(\"","walls":[],"actions":[]})", 1));
}

std::string ConfigError(const std::string& toml) {
  gridppo::ppo::Config cfg;
  try {
    gridppo::ppo::ApplyToml(cfg, toml, "bad.toml");
    gridppo::ppo::Validate(cfg);
  } catch (const gridppo::ppo::ConfigError& e) {
    return e.what();
  } catch (const gridppo::ppo::ConfigFileError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ReliabilityBadFileTest, ConfigParserRejectsMalformedText) {
  EXPECT_EQ(ConfigError("[ppo]\nlr = 3e-4\n"), "(no error)");
  EXPECT_NE(ConfigError("[ppo]\nlr = 3e-").find("bad.toml"), std::string::npos);
  EXPECT_NE(ConfigError("[ppo]\nlr = 3e-").find("TOML syntax error"), std::string::npos);
  EXPECT_NE(ConfigError("[pp").find("TOML syntax error"), std::string::npos);
  EXPECT_NE(ConfigError("[run]\nname = \"\xff\xfe\"\n").find("TOML syntax error"), std::string::npos);
  EXPECT_NE(ConfigError("\xc3\x28 = 1\n").find("TOML syntax error"), std::string::npos);
  EXPECT_NE(ConfigError("a = " + std::string(100000, '[')).find("TOML syntax error"), std::string::npos);
  EXPECT_NE(ConfigError("a = " + std::string(100000, '{')).find("TOML syntax error"), std::string::npos);
  EXPECT_NE(ConfigError(std::string(100000, '[')).find("TOML syntax error"), std::string::npos);
  EXPECT_NE(ConfigError("[run]\ntotal_timesteps = 99999999999999999999999\n").find("bad.toml"), std::string::npos);
  EXPECT_NE(ConfigError("[run]\ntotal_timesteps = -1\n").find("run.total_timesteps"), std::string::npos);
  EXPECT_EQ(ConfigError(std::string("[env]\nsize = 10\0\n", 14)).find("(no error)"), std::string::npos);
}

class CheckpointFiles : public testing::Test {
 protected:
  void SetUp() override {
    cfg_ = gridppo::ppo::LoadConfig("phase1", std::nullopt,
                                    {"env.view_size=3", "env.n_envs=2", "ppo.n_steps=8", "ppo.batch_size=16",
                                     "policy.pi=[4]", "policy.vf=[4]", "run.total_timesteps=16", "run.threads=1"});
    gridppo::ppo::Learner learner(cfg_);
    learner.RunUpdate();
    good_ = (tmp_ / "good.safetensors").string();
    gridppo::ppo::SaveCheckpoint(good_, learner);
    bytes_ = Slurp(good_);
  }
  // The loader's answer for these bytes: the error message, or "(loaded)".
  std::string Load(const std::string& bytes) {
    const std::string path = (tmp_ / "bad.safetensors").string();
    WriteFile(path, bytes);
    try {
      gridppo::ppo::Learner learner(cfg_);
      gridppo::ppo::LoadCheckpoint(path, learner);
    } catch (const gridppo::nn::CheckpointError& e) {
      std::string m = e.what();
      return m.rfind(path + ": ", 0) == 0 ? m.substr(path.size() + 2) : "(no path) " + m;
    }
    return "(loaded)";
  }
  // The file rewritten with one tensor replaced (CRC and offsets recomputed).
  std::string Rewritten(const std::string& name, gridppo::nn::DType dtype, std::vector<int64_t> shape) {
    const auto f = gridppo::nn::SafetensorsFile::Parse(std::vector<unsigned char>(bytes_.begin(), bytes_.end()), "x");
    std::vector<std::vector<unsigned char>> keep;
    std::vector<gridppo::nn::TensorToWrite> t;
    for (const auto& [n, e] : f.entries()) {
      size_t size = e.end - e.begin;
      gridppo::nn::TensorToWrite w{n, e.dtype, e.shape, nullptr};
      if (n == name) {
        w.dtype = dtype;
        w.shape = shape;
        size = gridppo::nn::SizeOf(dtype);
        for (int64_t d : shape) size *= static_cast<size_t>(d);
      }
      keep.emplace_back(size, 0);
      t.push_back(w);
    }
    // Data pointers are taken after `keep` stops growing.
    size_t i = 0;
    for (const auto& [n, e] : f.entries()) {
      // Empty tensors have no storage: memcpy's pointers must not be null even for 0 bytes.
      if (n != name && e.end > e.begin) {
        std::memcpy(keep[i].data(), bytes_.data() + 8 + HeaderLen() + e.begin, e.end - e.begin);
      }
      t[i].data = keep[i].data();
      ++i;
    }
    std::map<std::string, std::string> meta = f.metadata();
    meta.erase("crc32");
    meta.erase("format");
    const std::string path = (tmp_ / "rewritten.safetensors").string();
    gridppo::nn::WriteSafetensors(path, t, meta);
    return Slurp(path);
  }
  uint64_t HeaderLen() const {
    uint64_t n = 0;
    std::memcpy(&n, bytes_.data(), 8);
    return n;
  }
  std::string WithHeader(const std::string& header, const std::string& payload = "") {
    std::string out(8, '\0');
    const uint64_t n = header.size();
    std::memcpy(out.data(), &n, 8);
    return out + header + payload;
  }

  TempDir tmp_;
  gridppo::ppo::Config cfg_;
  std::string good_, bytes_;
};

TEST_F(CheckpointFiles, GoodFileLoads) { EXPECT_EQ(Load(bytes_), "(loaded)"); }

TEST_F(CheckpointFiles, TruncatedFilesAreRejected) {
  EXPECT_EQ(Load(""), "truncated: 0 bytes, less than the 8-byte header length");
  EXPECT_EQ(Load(bytes_.substr(0, 5)), "truncated: 5 bytes, less than the 8-byte header length");
  EXPECT_EQ(Load(bytes_.substr(0, 100)),
            "truncated: header length " + std::to_string(HeaderLen()) + " but only 92 bytes follow");
  for (size_t n : {size_t{8} + HeaderLen() / 2, 8 + HeaderLen(), 8 + HeaderLen() + 1, bytes_.size() - 1}) {
    const std::string m = Load(bytes_.substr(0, n));
    if (n < 8 + HeaderLen()) {
      EXPECT_EQ(m, "truncated: header length " + std::to_string(HeaderLen()) + " but only " + std::to_string(n - 8) +
                       " bytes follow");
      continue;
    }
    EXPECT_NE(m.find("outside the " + std::to_string(n - 8 - HeaderLen()) + "-byte payload"), std::string::npos)
        << n << ": " << m;
  }
}

TEST_F(CheckpointFiles, WrongMagicAndHugeDeclaredSizesAreRejected) {
  std::string b = bytes_;
  const uint64_t huge = ~uint64_t{0};
  std::memcpy(b.data(), &huge, 8);
  EXPECT_EQ(Load(b), "header length 18446744073709551615 exceeds the 100000000-byte limit");
  EXPECT_EQ(Load("PK\x03\x04garbage-zip-file"), "header length 7093839458138803024 exceeds the 100000000-byte limit");
  EXPECT_EQ(Load(WithHeader("not json")), "header is not valid JSON");
  EXPECT_EQ(Load(WithHeader("[1,2]")), "header is not a JSON object");
  EXPECT_EQ(Load(WithHeader(R"({"a":{"dtype":"F32","shape":[4611686018427387904,8],"data_offsets":[0,0]}})")),
            "tensor 'a' declares a size that overflows 64 bits");
  EXPECT_EQ(Load(WithHeader(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,18446744073709551615]}})")),
            "tensor 'a' has data_offsets [0, 18446744073709551615) outside the 0-byte payload");
  EXPECT_EQ(Load(WithHeader(R"({"a":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]}})", "abcd")),
            "tensor 'a' has a shape entry that is not a non-negative integer");
  // Not a gridppo checkpoint: the format marker is the magic number.
  EXPECT_EQ(Load(WithHeader(R"({"__metadata__":{"crc32":"00000000"}})")),
            "not a gridppo learner checkpoint (metadata 'gridppo' is missing, expected 'gridppo-checkpoint-1')");
  std::string other = bytes_;
  const size_t at = other.find("gridppo-checkpoint-1");
  ASSERT_NE(at, std::string::npos);
  other[at + 19] = '9';
  EXPECT_EQ(Load(other), "not a gridppo learner checkpoint (metadata 'gridppo' is 'gridppo-checkpoint-9', expected "
                         "'gridppo-checkpoint-1')");
}

TEST_F(CheckpointFiles, WrongShapesAndDtypesAreRejected) {
  EXPECT_EQ(Load(Rewritten("action_net.weight", gridppo::nn::DType::kF32, {5, 4})),
            "tensor 'action_net.weight' has shape [5, 4] but [7, 4] was expected");
  EXPECT_EQ(Load(Rewritten("action_net.weight", gridppo::nn::DType::kF64, {7, 4})),
            "tensor 'action_net.weight' has dtype F64 but F32 was expected");
  EXPECT_EQ(Load(Rewritten("vecnorm.obs_mean", gridppo::nn::DType::kF64, {26})),
            "tensor 'vecnorm.obs_mean' has shape [26] but [27] was expected");
  EXPECT_EQ(Load(Rewritten("learner.counters", gridppo::nn::DType::kI32, {3})),
            "tensor 'learner.counters' has dtype I32 but I64 was expected");
  EXPECT_EQ(Load(Rewritten("episodes.lengths", gridppo::nn::DType::kI32, {1000})),
            "episodes.returns and episodes.lengths disagree in size");
  // A dtype name in the header that disagrees with the byte count.
  std::string b = bytes_;
  const size_t at = b.find(R"("dtype":"F32")");
  ASSERT_NE(at, std::string::npos);
  b.replace(at, 13, R"("dtype":"F64")");
  const std::string m = Load(b);
  EXPECT_NE(m.find("and dtype F64 ("), std::string::npos) << m;
  EXPECT_NE(m.find("bytes) but data_offsets span"), std::string::npos) << m;
}

TEST_F(CheckpointFiles, WrongCrcIsRejected) {
  std::string b = bytes_;
  b[b.size() - 3] ^= 0x40;
  const std::string m = Load(b);
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  GTEST_SKIP() << "CRC checks are off in fuzzing builds";
#endif
  EXPECT_EQ(m.rfind("payload CRC32 is ", 0), 0u) << m;
  EXPECT_NE(m.find(" (corrupted file)"), std::string::npos) << m;
}

TEST_F(CheckpointFiles, NonUtf8AndDeeplyNestedHeadersAreRejected) {
  EXPECT_EQ(Load(WithHeader("{\"\xff\xfe\":1}")), "header is not valid JSON");
  EXPECT_EQ(Load(WithHeader(std::string(100000, '['))), "header is not valid JSON");
  EXPECT_EQ(Load(WithHeader(std::string(100000, '[') + std::string(100000, ']'))), "header is not a JSON object");
  EXPECT_EQ(Load(WithHeader(R"({"__metadata__":{"x":)" + std::string(100000, '[') + std::string(100000, ']') + "}}")),
            "__metadata__.x is not a string");
  EXPECT_EQ(Load(WithHeader(R"({"a":)" + std::string(100000, '[') + std::string(100000, ']') + "}")),
            "tensor 'a' needs \"dtype\" (string), \"shape\" (array) and \"data_offsets\" ([begin, end])");
}

TEST_F(CheckpointFiles, BadConfigInsideTheCheckpointIsRejected) {
  std::string b = bytes_;
  const std::string key = "total_timesteps = 16";
  const size_t at = b.find(key);
  ASSERT_NE(at, std::string::npos);
  b[at + key.size() - 1] = 'x';  // "total_timesteps = 1x": same length, so the header stays the same size
  const std::string path = (tmp_ / "badcfg.safetensors").string();
  WriteFile(path, b);
  const std::string m = ErrorOf<gridppo::ppo::ConfigFileError>([&] { (void)gridppo::ppo::CheckpointConfig(path); });
  EXPECT_EQ(m.rfind(path + " (metadata 'config')", 0), 0u) << m;
  EXPECT_NE(m.find("TOML syntax error"), std::string::npos) << m;
}

// ---------------------------------------------------------------------------------------------------------------
// Inputs the fuzzers found (tests/fuzz/regressions/<target>/*): each must give a typed error or parse, not crash.

fs::path Regressions(const char* target) { return fs::path(__FILE__).parent_path().parent_path() / "fuzz" /
                                                  "regressions" / target; }

std::vector<fs::path> RegressionInputs(const char* target) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(Regressions(target), ec)) out.push_back(e.path());
  return out;
}

TEST(ReliabilityFuzzRegressionTest, TraceInputs) {
  for (const fs::path& p : RegressionInputs("trace")) {
    std::istringstream in(Slurp(p));
    try {
      for (const auto& t : gridppo::engine::ParseTraces(in)) (void)gridppo::engine::FormatTrace(t);
    } catch (const gridppo::engine::TraceError&) {
    }
  }
}

TEST(ReliabilityFuzzRegressionTest, ConfigInputs) {
  for (const fs::path& p : RegressionInputs("config")) (void)ConfigError(Slurp(p));
}

TEST_F(CheckpointFiles, FuzzRegressionInputs) {
  for (const fs::path& p : RegressionInputs("checkpoint")) (void)Load(Slurp(p));
}

}  // namespace
}  // namespace gridppo::reliability_test

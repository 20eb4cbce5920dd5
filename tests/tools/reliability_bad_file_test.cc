// Reliability: the trace, config and checkpoint parsers fed malformed input (and the fuzzers' regressions)
// give typed errors with clear messages, never a crash.
#include <sys/stat.h>
#include <zlib.h>

#include <functional>
#include <map>

#include "../fuzz/env_state_input.h"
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

const std::string kNotACheckpoint =
    "not a gridppo checkpoint (not even a safetensors file: no JSON header after the 8-byte length)";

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
  // The file rewritten (signed again, offsets recomputed) with one tensor replaced: another dtype or shape (zero
  // bytes), or (with `values`) the same dtype and shape holding these bytes; `edit_meta` may change the metadata.
  std::string Rewritten(const std::string& name, gridppo::nn::DType dtype, std::vector<int64_t> shape,
                        const std::string* values = nullptr,
                        const std::function<void(std::map<std::string, std::string>&)>& edit_meta = {}) {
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
      if (n == name && values != nullptr) {
        EXPECT_EQ(values->size(), keep[i].size()) << name;
        std::memcpy(keep[i].data(), values->data(), std::min(values->size(), keep[i].size()));
      }
      t[i].data = keep[i].data();
      ++i;
    }
    std::map<std::string, std::string> meta = f.metadata();
    meta.erase("crc32");
    meta.erase("format");
    if (edit_meta) edit_meta(meta);
    const std::string path = (tmp_ / "rewritten.safetensors").string();
    gridppo::nn::WriteSafetensors(path, t, meta);
    return Slurp(path);
  }
  // The good file with one tensor's bytes replaced (same dtype and shape), signed again.
  std::string WithValues(const std::string& name, const std::string& values) {
    const auto f = gridppo::nn::SafetensorsFile::Parse(std::vector<unsigned char>(bytes_.begin(), bytes_.end()), "x");
    const auto& e = f.entries().at(name);
    return Rewritten(name, e.dtype, e.shape, &values);
  }
  // The good tensor's bytes.
  std::string Values(const std::string& name) {
    const auto f = gridppo::nn::SafetensorsFile::Parse(std::vector<unsigned char>(bytes_.begin(), bytes_.end()), "x");
    const auto& e = f.entries().at(name);
    return bytes_.substr(8 + HeaderLen() + e.begin, e.end - e.begin);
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
  EXPECT_EQ(Load("PK\x03\x04garbage-zip-file"), kNotACheckpoint);
  EXPECT_EQ(Load(WithHeader("not json")), kNotACheckpoint);
  EXPECT_EQ(Load(WithHeader("[1,2]")), kNotACheckpoint);
  EXPECT_EQ(Load(WithHeader("{not json")), "header is not valid JSON");
  EXPECT_EQ(Load(WithHeader(R"({"a":{"dtype":"F32","shape":[4611686018427387904,8],"data_offsets":[0,0]}})")),
            "tensor 'a' declares a size that overflows 64 bits");
  EXPECT_EQ(Load(WithHeader(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,18446744073709551615]}})")),
            "tensor 'a' has data_offsets [0, 18446744073709551615) outside the 0-byte payload");
  EXPECT_EQ(Load(WithHeader(R"({"a":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]}})", "abcd")),
            "tensor 'a' has a shape entry that is not a non-negative integer");
  // Not a gridppo checkpoint: the format marker is the magic number.
  const std::string empty = (tmp_ / "empty.safetensors").string();
  gridppo::nn::WriteSafetensors(empty, {}, {});
  EXPECT_EQ(Load(Slurp(empty)),
            "not a gridppo learner checkpoint (metadata 'gridppo' is missing, expected 'gridppo-checkpoint-2')");
  const std::string other = Rewritten("adam.step", gridppo::nn::DType::kI64, {1}, nullptr,
                                      [](auto& meta) { meta["gridppo"] = "gridppo-checkpoint-9"; });
  EXPECT_EQ(Load(other), "not a gridppo learner checkpoint (metadata 'gridppo' is 'gridppo-checkpoint-9', expected "
                         "'gridppo-checkpoint-2')");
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
  EXPECT_EQ(m.rfind("CRC32 of header and payload is ", 0), 0u) << m;
  EXPECT_NE(m.find(" (the file was corrupted or edited)"), std::string::npos) << m;
}

TEST_F(CheckpointFiles, NonUtf8AndDeeplyNestedHeadersAreRejected) {
  EXPECT_EQ(Load(WithHeader("{\"\xff\xfe\":1}")), "header is not valid JSON");
  EXPECT_EQ(Load(WithHeader(std::string(100000, '['))), kNotACheckpoint);
  EXPECT_EQ(Load(WithHeader(std::string(100000, '[') + std::string(100000, ']'))), kNotACheckpoint);
  EXPECT_EQ(Load(WithHeader("{" + std::string(100000, '[') + std::string(100000, ']') + "}")),
            "header is not valid JSON");
  // Refused while parsing, past the 3 levels a header has: the tree is then shallow enough to free leaves first
  // without allocating (engine/base/json_dom.h).
  EXPECT_EQ(Load(WithHeader(R"({"__metadata__":{"x":)" + std::string(100000, '[') + std::string(100000, ']') + "}}")),
            "header is not a safetensors header: nested deeper than 8 levels");
  EXPECT_EQ(Load(WithHeader(R"({"a":)" + std::string(100000, '[') + std::string(100000, ']') + "}")),
            "header is not a safetensors header: nested deeper than 8 levels");
  EXPECT_EQ(Load(WithHeader(R"({"__metadata__":{"x":[[[[[[]]]]]]}})")), "__metadata__.x is not a string");
}

TEST_F(CheckpointFiles, BadConfigInsideTheCheckpointIsRejected) {
  // Signed again, so that the config itself is what fails.
  const std::string b = Rewritten("adam.step", gridppo::nn::DType::kI64, {1}, nullptr, [](auto& meta) {
    const std::string key = "total_timesteps = 16";
    const size_t at = meta["config"].find(key);
    ASSERT_NE(at, std::string::npos);
    meta["config"][at + key.size() - 1] = 'x';
  });
  const std::string path = (tmp_ / "badcfg.safetensors").string();
  WriteFile(path, b);
  const std::string m = ErrorOf<gridppo::ppo::ConfigFileError>([&] { (void)gridppo::ppo::CheckpointConfig(path); });
  EXPECT_EQ(m.rfind(path + " (metadata 'config')", 0), 0u) << m;
  EXPECT_NE(m.find("TOML syntax error"), std::string::npos) << m;
}

// The header is signed with the payload: the stored config and the tensor table cannot be edited unnoticed.
TEST_F(CheckpointFiles, EditedHeadersAreRefused) {
  const auto edited = [&](const std::string& from, const std::string& to) {
    std::string b = bytes_;
    const size_t at = b.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    EXPECT_EQ(from.size(), to.size());
    if (at != std::string::npos) b.replace(at, from.size(), to);
    return Load(b);
  };
  const std::string crc = "CRC32 of header and payload is ";
#ifndef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  EXPECT_EQ(edited("max_steps = 400", "max_steps = 900").rfind(crc, 0), 0u);
  EXPECT_EQ(edited("wall_prob = 0.025", "wall_prob = 0.925").rfind(crc, 0), 0u);
  // Two tensors of one size trade data_offsets: still a valid tiling, but each would read the other's values.
  const auto f = gridppo::nn::SafetensorsFile::Parse(std::vector<unsigned char>(bytes_.begin(), bytes_.end()), "x");
  const auto offsets = [&](const std::string& name) {
    const auto& e = f.entries().at(name);
    return "\"data_offsets\":[" + std::to_string(e.begin) + "," + std::to_string(e.end) + "]";
  };
  const std::string a = offsets("adam.exp_avg.action_net.bias"), b = offsets("adam.exp_avg_sq.action_net.bias");
  ASSERT_EQ(a.size(), b.size());
  std::string swapped = bytes_;
  const size_t pa = swapped.find(a), pb = swapped.find(b);
  ASSERT_NE(pa, std::string::npos);
  ASSERT_NE(pb, std::string::npos);
  swapped.replace(pa, a.size(), b);
  swapped.replace(pb, b.size(), a);
  EXPECT_EQ(Load(swapped).rfind(crc, 0), 0u) << Load(swapped);
  // A file signed the old way (payload only, gridppo-checkpoint-1) is refused by name, not as corruption.
  std::string old = bytes_;
  const size_t digits = old.find("\"crc32\":\"") + 9;
  char hex[9];
  const auto* payload = reinterpret_cast<const Bytef*>(old.data() + 8 + HeaderLen());
  std::snprintf(hex, sizeof hex, "%08lx", crc32(crc32(0L, Z_NULL, 0), payload, static_cast<uInt>(old.size() - 8 - HeaderLen())));
  old.replace(digits, 8, hex);
  EXPECT_EQ(Load(old).rfind("its CRC32 covers only the payload, as in checkpoints of format gridppo-checkpoint-1", 0),
            0u)
      << Load(old);
#endif
}

// A CRC-valid checkpoint whose engine state is out of its domain is refused before anything is restored.
TEST_F(CheckpointFiles, OutOfDomainEngineStateIsRefused) {
  const auto bytes_of = [](std::initializer_list<int32_t> v) {
    return std::string(reinterpret_cast<const char*>(std::data(v)), v.size() * sizeof(int32_t));
  };
  std::string dir = Values("env.agent_dir");
  ASSERT_EQ(dir.size(), 2u);
  dir[1] = static_cast<char>(255);
  EXPECT_EQ(Load(WithValues("env.agent_dir", dir)), "env.agent_dir[1] = 255 is outside 0..3");
  std::string x = Values("env.agent_x");
  x[0] = 10;
  EXPECT_EQ(Load(WithValues("env.agent_x", x)), "env.agent_x[0] = 10 is outside 1..8");
  std::string steps = Values("env.step_count");
  const int32_t minus_seven = -7;
  std::memcpy(steps.data() + 4, &minus_seven, 4);  // env 1
  EXPECT_EQ(Load(WithValues("env.step_count", steps)), "env.step_count[1] = -7 is outside 0..400 (max_steps)");
  EXPECT_EQ(Load(WithValues("env.episode_length", bytes_of({3, 0}))).rfind("env.episode_length[0] = 3 differs from", 0),
            0u);
  std::string walls = Values("env.walls");
  walls.assign(walls.size(), '\0');  // no wall anywhere, not even on the border
  EXPECT_EQ(Load(WithValues("env.walls", walls)), "env.walls[0] has no wall at border cell (-2, -1)");
  EXPECT_EQ(Load(WithValues("rollout.episode_starts", std::string("\x01\x02", 2))),
            "rollout.episode_starts[1] = 2 is outside 0..1");
  const int64_t counters[3] = {1, -5, 10};
  EXPECT_EQ(Load(WithValues("learner.counters", std::string(reinterpret_cast<const char*>(counters), 24))),
            "learner.counters[1] = -5 is negative");
  // Nothing was restored: a learner that refused a bad file is still the fresh one.
  const std::string path = (tmp_ / "bad-dir.safetensors").string();
  WriteFile(path, WithValues("env.agent_dir", dir));
  gridppo::ppo::Learner learner(cfg_);
  const std::vector<float> before(learner.net().params().begin(), learner.net().params().end());
  EXPECT_THROW(gridppo::ppo::LoadCheckpoint(path, learner), gridppo::nn::CheckpointError);
  EXPECT_TRUE(std::equal(before.begin(), before.end(), learner.net().params().begin()));
  EXPECT_EQ(learner.rollout().env().agent_dir(1), gridppo::ppo::Learner(cfg_).rollout().env().agent_dir(1));
  // The unchanged bytes pass (so each case above fails for its stated reason).
  EXPECT_EQ(Load(WithValues("env.agent_dir", Values("env.agent_dir"))), "(loaded)");
}

// Where a checkpoint should be: a PNG, a directory, /dev/zero behind a symlink, a FIFO.
TEST_F(CheckpointFiles, NonCheckpointFilesGetAClearMessage) {
  const std::string png("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x10", 20);
  EXPECT_EQ(Load(png), kNotACheckpoint);
  const auto error = [](const std::string& path) {
    try {
      (void)gridppo::ppo::CheckpointConfig(path);
    } catch (const gridppo::nn::CheckpointError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const fs::path dir = tmp_ / "latest.safetensors";
  fs::create_directories(dir);
  EXPECT_EQ(error(dir.string()), "cannot read checkpoint '" + dir.string() + "' (it is a directory, not a regular file)");
  const fs::path zero = tmp_ / "zero.safetensors";
  fs::create_symlink("/dev/zero", zero);
  EXPECT_EQ(error(zero.string()),
            "cannot read checkpoint '" + zero.string() + "' (it is a character device, not a regular file)");
  const fs::path fifo = tmp_ / "fifo.safetensors";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(error(fifo.string()), "cannot read checkpoint '" + fifo.string() + "' (it is a FIFO, not a regular file)");
}

// The same through the CLI: every loader of a user file (eval, train --resume, --config, replay) refuses a
// directory, /dev/zero or a non-checkpoint with exit 2 and a message, without reading it or hanging.
TEST(ReliabilityBadFileTest, CliLoadersRefuseNonRegularAndForeignFiles) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  fs::create_directories(run / "checkpoints" / "latest.safetensors");  // a directory where the checkpoint should be
  WriteFile(run / "config.toml", "[env]\nn_envs = 2\n");
  const fs::path png = tmp / "picture.png";
  WriteFile(png, std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x10\0\0\0\x10", 24));
  const fs::path zero = tmp / "zero.toml";
  fs::create_symlink("/dev/zero", zero);
  const fs::path fifo = tmp / "fifo.jsonl";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string latest = (run / "checkpoints" / "latest.safetensors").string();
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"eval", run.string(), "--episodes", "1"},
       "gridppo: error: cannot read checkpoint '" + latest + "' (it is a directory, not a regular file)\n"},
      {{"eval", png.string(), "--episodes", "1"},
       "gridppo: error: " + png.string() + ": " + kNotACheckpoint + "\n"},
      {{"train", "--resume", run.string(), "--quiet"},
       "gridppo: error: cannot read checkpoint '" + latest + "' (it is a directory, not a regular file)\n"},
      {{"train", "--config", zero.string(), "--print-config"},
       "gridppo: error: cannot read config file '" + zero.string() + "' (it is a character device, not a regular file)\n"},
      {{"replay", tmp.path().string()},
       "gridppo: error: cannot read trace file '" + tmp.path().string() + "' (it is a directory, not a regular file)\n"},
      {{"replay", "/dev/zero"},
       "gridppo: error: cannot read trace file '/dev/zero' (it is a character device, not a regular file)\n"},
      {{"replay", fifo.string()},
       "gridppo: error: cannot read trace file '" + fifo.string() + "' (it is a FIFO, not a regular file)\n"},
  };
  int i = 0;
  for (const Case& c : cases) {
    std::string err;
    EXPECT_EQ(RunCli(c.args, tmp / ("case" + std::to_string(i++)), &err), 2) << c.args[0] << " " << c.args[1];
    EXPECT_EQ(err, c.message);
  }
  const fs::path blank = tmp / "blank.jsonl";
  WriteFile(blank, "\n  \n");
  std::string err;
  EXPECT_EQ(RunCli({"replay", blank.string()}, tmp / "blank", &err), 2);
  EXPECT_EQ(err, "gridppo: error: trace file '" + blank.string() + "' holds no trace (every line is blank)\n");
}

// The files a resume reads back from its run directory go through the same reader: a FIFO (which would block the
// read for ever, SIGTERM or not) or /dev/zero (an endless read) under their names is refused with exit 2 in
// seconds, and the run resumes once the file is back.
TEST(ReliabilityBadFileTest, ResumeRefusesAFifoOrDeviceAmongItsRunFiles) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  std::string err;
  ASSERT_EQ(RunCli(SmallRun(run, 1024), tmp / "train", &err), 0) << err;
  WriteFile(run / "checkpoints" / "best_pending.txt", "0\n");  // an update the resume does not redo: no pick
  struct Planted {
    fs::path file;
    bool fifo;  // else a symlink to /dev/zero
    std::string what, kind;
  };
  const std::vector<Planted> planted = {
      {run / "progress.csv", true, "progress file", "a FIFO"},
      {run / "progress.csv", false, "progress file", "a character device"},
      {run / "checkpoints" / "best_score.txt", true, "best score file", "a FIFO"},
      {run / "checkpoints" / "best_pending.txt", true, "best-pick file", "a FIFO"},
  };
  int i = 0;
  for (const Planted& p : planted) {
    const std::string bytes = Slurp(p.file);
    fs::remove(p.file);
    if (p.fifo) {
      ASSERT_EQ(::mkfifo(p.file.c_str(), 0600), 0);
    } else {
      fs::create_symlink("/dev/zero", p.file);
    }
    Child c({"train", "--resume", run.string(), "--quiet"}, tmp / ("resume" + std::to_string(i++)));
    const auto until = std::chrono::steady_clock::now() + 60s;
    while (!c.Exited() && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(10ms);
    ASSERT_TRUE(c.Exited()) << p.file << ": the resume hangs on it";
    EXPECT_EQ(c.Wait(), 2) << p.file;
    EXPECT_EQ(c.err(), "gridppo: error: cannot read " + p.what + " '" + p.file.string() + "' (it is " + p.kind +
                           ", not a regular file)\n");
    fs::remove(p.file);
    WriteFile(p.file, bytes);
  }
  EXPECT_EQ(RunCli({"train", "--resume", run.string(), "--quiet"}, tmp / "resume_ok", &err), 0) << err;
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

TEST(ReliabilityFuzzRegressionTest, EnvStateInputs) {
  for (const fs::path& p : RegressionInputs("env_state")) {
    const std::string bytes = Slurp(p);
    EXPECT_TRUE(gridppo::fuzz::RunEnvStateInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size())) << p;
  }
}

TEST_F(CheckpointFiles, FuzzRegressionInputs) {
  for (const fs::path& p : RegressionInputs("checkpoint")) (void)Load(Slurp(p));
}

}  // namespace
}  // namespace gridppo::reliability_test

// safetensors: bit-exact round trips, every rejection path with its exact message, shape checks on load into a
// network, and (if python3 + numpy are installed) that numpy alone can read the file.
#include "nn/safetensors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include <zlib.h>

#include "nn/actor_critic.h"
#include "nn/parameter_io.h"
#include "test_util.h"

namespace gridppo::nn {
namespace {

std::vector<unsigned char> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void WriteBytes(const std::string& path, const std::vector<unsigned char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}
// A file with a hand-written header (length-prefixed) and payload.
void WriteRaw(const std::string& path, const std::string& header, const std::vector<unsigned char>& payload) {
  std::vector<unsigned char> bytes(8);
  const std::uint64_t n = header.size();
  std::memcpy(bytes.data(), &n, 8);
  bytes.insert(bytes.end(), header.begin(), header.end());
  bytes.insert(bytes.end(), payload.begin(), payload.end());
  WriteBytes(path, bytes);
}
// The same with the CRC field signed as the writer signs it: zlib CRC32 of the file with its 8 digits read as '0's.
void WriteSigned(const std::string& path, std::string header, const std::vector<unsigned char>& payload) {
  const std::size_t at = header.find("\"crc32\":\"00000000\"");
  ASSERT_NE(at, std::string::npos);
  std::vector<unsigned char> bytes(8);
  const std::uint64_t n = header.size();
  std::memcpy(bytes.data(), &n, 8);
  bytes.insert(bytes.end(), header.begin(), header.end());
  bytes.insert(bytes.end(), payload.begin(), payload.end());
  const uLong crc = crc32(crc32(0L, Z_NULL, 0), bytes.data(), static_cast<uInt>(bytes.size()));
  char digits[9];
  std::snprintf(digits, sizeof digits, "%08lx", crc);
  std::memcpy(bytes.data() + 8 + at + 9, digits, 8);
  WriteBytes(path, bytes);
}
std::string ErrorOf(const std::string& path) {
  try {
    SafetensorsFile::Read(path);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SafetensorsTest, RoundTripIsBitExactForEveryDtype) {
  const std::string path = (testing::TempDir() / "all.safetensors").string();
  const std::vector<float> f{1.5f, -0.0f, std::numeric_limits<float>::denorm_min(),
                             std::numeric_limits<float>::infinity(), std::nanf("0x123")};
  const std::vector<double> d{3.141592653589793, -1e-300};
  const std::vector<std::int32_t> i32{-7, 2147483647};
  const std::vector<std::int64_t> i64{-1, std::numeric_limits<std::int64_t>::min()};
  const std::vector<std::uint8_t> u8{0, 255, 7};
  const std::vector<std::uint64_t> u64{std::numeric_limits<std::uint64_t>::max()};
  WriteSafetensors(path,
                   {TensorToWrite::Of<float>("f", {5}, f), TensorToWrite::Of<double>("d", {2, 1}, d),
                    TensorToWrite::Of<std::int32_t>("i32", {2}, i32), TensorToWrite::Of<std::int64_t>("i64", {2}, i64),
                    TensorToWrite::Of<std::uint8_t>("u8", {3}, u8), TensorToWrite::Of<std::uint64_t>("u64", {}, u64)},
                   {{"config", "{\"x\":1}"}});
  const SafetensorsFile file = SafetensorsFile::Read(path);
  const auto f2 = file.Get<float>("f");
  ASSERT_EQ(f2.size(), f.size());
  EXPECT_EQ(std::memcmp(f2.data(), f.data(), f.size() * sizeof(float)), 0);  // bitwise, nan payload included
  EXPECT_EQ(file.Get<double>("d"), d);
  EXPECT_EQ(file.entries().at("d").shape, (std::vector<std::int64_t>{2, 1}));
  EXPECT_EQ(file.Get<std::int32_t>("i32"), i32);
  EXPECT_EQ(file.Get<std::int64_t>("i64"), i64);
  EXPECT_EQ(file.Get<std::uint8_t>("u8"), u8);
  EXPECT_EQ(file.Get<std::uint64_t>("u64"), u64);
  EXPECT_EQ(file.metadata().at("config"), "{\"x\":1}");
  EXPECT_EQ(file.metadata().at("crc32").size(), 8u);
  // Header padded so the payload starts 8-byte aligned.
  const auto bytes = ReadBytes(path);
  std::uint64_t n = 0;
  std::memcpy(&n, bytes.data(), 8);
  EXPECT_EQ(n % 8, 0u);
  // No temporary file is left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(path).parent_path())) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(SafetensorsTest, NetworkRoundTripIsBitExactAndKeepsTheConfig) {
  const std::string path = (testing::TempDir() / "net.safetensors").string();
  ActorCritic a(ActorCriticConfig{}, 1);
  SaveParameters(path, a, {{"note", "hello"}});
  ActorCritic b(ActorCriticConfig{}, 2);
  ASSERT_NE(std::memcmp(a.params().data(), b.params().data(), a.num_params() * 4), 0);
  LoadParameters(path, b);
  EXPECT_EQ(std::memcmp(a.params().data(), b.params().data(), a.num_params() * 4), 0);
  const SafetensorsFile file = SafetensorsFile::Read(path);
  EXPECT_EQ(file.metadata().at("config"), ToJson(a.config()));
  EXPECT_EQ(file.metadata().at("note"), "hello");
  EXPECT_EQ(file.entries().at("action_net.weight").shape, (std::vector<std::int64_t>{7, 64}));
  const ActorCriticConfig back = ActorCriticConfigFromJson(file.metadata().at("config"));
  EXPECT_EQ(back.pi_widths, a.config().pi_widths);
  EXPECT_EQ(back.activation, a.config().activation);
}

TEST(SafetensorsTest, ShapeMismatchOnLoadIsRejectedAndLeavesTheNetworkAlone) {
  const std::string path = (testing::TempDir() / "net5.safetensors").string();
  ActorCriticConfig five;
  five.n_actions = 5;
  SaveParameters(path, ActorCritic(five, 1));
  ActorCritic net(ActorCriticConfig{}, 3);
  const std::vector<float> before(net.params().begin(), net.params().end());
  try {
    LoadParameters(path, net);
    FAIL();
  } catch (const CheckpointError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": tensor 'action_net.weight' has shape [5, 64] but [7, 64] was expected");
  }
  EXPECT_TRUE(std::equal(before.begin(), before.end(), net.params().begin()));
}

TEST(SafetensorsTest, MissingTensorAndWrongDtypeAreRejected) {
  const std::string path = (testing::TempDir() / "x.safetensors").string();
  const std::vector<double> d{1.0};
  WriteSafetensors(path, {TensorToWrite::Of<double>("a", {1}, d)}, {});
  const SafetensorsFile file = SafetensorsFile::Read(path);
  try {
    file.Get<float>("a");
    FAIL();
  } catch (const CheckpointError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": tensor 'a' has dtype F64 but F32 was expected");
  }
  try {
    file.Get<float>("b");
    FAIL();
  } catch (const CheckpointError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": tensor 'b' is missing");
  }
}

TEST(SafetensorsTest, FlippedPayloadByteFailsTheCrc) {
  const std::string path = (testing::TempDir() / "net.safetensors").string();
  SaveParameters(path, ActorCritic(ActorCriticConfig{}, 1));
  auto bytes = ReadBytes(path);
  const std::string crc = SafetensorsFile::Read(path).metadata().at("crc32");
  bytes[bytes.size() - 100] ^= 0x10;
  WriteBytes(path, bytes);
  const std::string msg = ErrorOf(path);
  const std::string prefix = path + ": CRC32 of header and payload is ";
  ASSERT_EQ(msg.substr(0, prefix.size()), prefix) << msg;
  EXPECT_EQ(msg.substr(prefix.size() + 8), " but the header says " + crc + " (the file was corrupted or edited)");
}

// The header is signed with the payload: an edited metadata value or swapped data_offsets fail like a flipped bit.
TEST(SafetensorsTest, EditedHeaderFailsTheCrc) {
  const std::string path = (testing::TempDir() / "edit.safetensors").string();
  const std::vector<float> a{1.0f}, b{3.0f};
  WriteSafetensors(path, {TensorToWrite::Of<float>("a", {1}, a), TensorToWrite::Of<float>("b", {1}, b)},
                   {{"config", "max_steps = 100"}});
  ASSERT_EQ(SafetensorsFile::Read(path).Get<float>("a"), a);
  const std::vector<unsigned char> good = ReadBytes(path);
  const std::string text(good.begin(), good.end());
  const std::string prefix = path + ": CRC32 of header and payload is ";
  // Metadata edited in place (same length, so the file is otherwise well-formed).
  std::string t = text;
  t.replace(t.find("max_steps = 100"), 15, "max_steps = 999");
  WriteBytes(path, std::vector<unsigned char>(t.begin(), t.end()));
  EXPECT_EQ(ErrorOf(path).substr(0, prefix.size()), prefix) << ErrorOf(path);
  // Swapped data_offsets: a reads b's bytes and b reads a's, and the tensors still tile the payload.
  t = text;
  const std::size_t oa = t.find("\"data_offsets\":[0,4]"), ob = t.find("\"data_offsets\":[4,8]");
  ASSERT_NE(oa, std::string::npos);
  ASSERT_NE(ob, std::string::npos);
  t.replace(oa, 20, "\"data_offsets\":[4,8]");
  t.replace(ob, 20, "\"data_offsets\":[0,4]");
  WriteBytes(path, std::vector<unsigned char>(t.begin(), t.end()));
  EXPECT_EQ(ErrorOf(path).substr(0, prefix.size()), prefix) << ErrorOf(path);
}

// A file signed the old way (CRC32 of the payload only) is refused, saying why.
TEST(SafetensorsTest, PayloadOnlyCrcOfOlderFilesIsRefused) {
  const std::string path = (testing::TempDir() / "old.safetensors").string();
  // CRC32 of 4 zero bytes is 2144df1c.
  WriteRaw(path, "{\"a\":{\"dtype\":\"U8\",\"shape\":[4],\"data_offsets\":[0,4]},\"__metadata__\":{\"crc32\":\"2144df1c\"}}",
           std::vector<unsigned char>(4, 0));
  EXPECT_EQ(ErrorOf(path), path + ": its CRC32 covers only the payload, as in checkpoints of format "
                                  "gridppo-checkpoint-1 and parameter files written before the header was signed; "
                                  "this version refuses them because their header (config, shapes, offsets) is "
                                  "unprotected: train again, or read it with the gridppo that wrote it");
}

TEST(SafetensorsTest, CrcFieldMustAppearOnceInTheWritersForm) {
  const std::string path = (testing::TempDir() / "crc.safetensors").string();
  const std::vector<unsigned char> four(4, 0);
  const std::string a = "{\"a\":{\"dtype\":\"U8\",\"shape\":[4],\"data_offsets\":[0,4]},";
  // Spaced out, so the digits cannot be found where the writer puts them.
  WriteRaw(path, a + "\"__metadata__\":{\"crc32\": \"2144df1c\"}}", four);
  EXPECT_EQ(ErrorOf(path), path + ": __metadata__.crc32 must appear once, as 8 hex digits");
  // Twice: which digits were signed would be ambiguous. The parse refuses any repeated key first.
  WriteRaw(path, a + "\"__metadata__\":{\"crc32\":\"00000000\",\"crc32\":\"2144df1c\"}}", four);
  EXPECT_EQ(ErrorOf(path), path + ": duplicate metadata key 'crc32'");
}

TEST(SafetensorsTest, NonSafetensorsBytesAreNamedAsSuch) {
  const std::string path = (testing::TempDir() / "pic.png").string();
  const std::vector<unsigned char> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
  EXPECT_FALSE(HasSafetensorsHeader(png));
  WriteBytes(path, png);
  EXPECT_EQ(ErrorOf(path), path + ": not a safetensors file (its JSON header would start at byte 8, which is 0, "
                                  "not '{')");
  EXPECT_TRUE(HasSafetensorsHeader(std::vector<unsigned char>(5, 0)));  // too short to tell: "truncated"
}

TEST(SafetensorsTest, WriterRefusesAHeaderTheReaderWouldRefuse) {
  const std::string path = (testing::TempDir() / "big.safetensors").string();
  const std::vector<float> f{1.0f};
  try {
    WriteSafetensors(path, {TensorToWrite::Of<float>("a", {1}, f)}, {{"config", std::string(100'000'001, 'x')}});
    FAIL();
  } catch (const CheckpointError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(path + ": header of more than 100000007 bytes", 0), 0u) << m;
    EXPECT_NE(m.find(" bytes exceeds the 100000000-byte limit of the reader"), std::string::npos) << m;
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(SafetensorsTest, TruncatedFilesAreRejected) {
  const std::string path = (testing::TempDir() / "net.safetensors").string();
  SaveParameters(path, ActorCritic(ActorCriticConfig{}, 1));
  const auto bytes = ReadBytes(path);
  std::uint64_t n = 0;
  std::memcpy(&n, bytes.data(), 8);

  WriteBytes(path, std::vector<unsigned char>(bytes.begin(), bytes.begin() + 5));
  EXPECT_EQ(ErrorOf(path), path + ": truncated: 5 bytes, less than the 8-byte header length");

  WriteBytes(path, std::vector<unsigned char>(bytes.begin(), bytes.begin() + 8 + 10));
  EXPECT_EQ(ErrorOf(path), path + ": truncated: header length " + std::to_string(n) + " but only 10 bytes follow");

  // Cut inside the payload: the last tensor's offsets now point past the end.
  WriteBytes(path, std::vector<unsigned char>(bytes.begin(), bytes.end() - 4));
  const std::size_t payload = bytes.size() - 8 - n - 4;
  const std::string msg = ErrorOf(path);
  EXPECT_NE(msg.find(") outside the " + std::to_string(payload) + "-byte payload"), std::string::npos) << msg;
  EXPECT_EQ(msg.substr(0, path.size() + 10), path + ": tensor '") << msg;
}

TEST(SafetensorsTest, MissingFileIsRejected) {
  const std::string path = (testing::TempDir() / "nope.safetensors").string();
  EXPECT_EQ(ErrorOf(path), "cannot read checkpoint '" + path + "' (No such file or directory)");
}

TEST(SafetensorsTest, BadHeadersAreRejectedWithTheirReason) {
  const std::string path = (testing::TempDir() / "bad.safetensors").string();
  const std::vector<unsigned char> four(4, 0);
  // CRC32 of 4 zero bytes is 2144df1c.
  const std::string meta = "\"__metadata__\":{\"crc32\":\"2144df1c\"}";
  struct Case {
    std::string header;
    std::vector<unsigned char> payload;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"{not json", four, "header is not valid JSON"},
      {"[1, 2]", four, "not a safetensors file (its JSON header would start at byte 8, which is 91, not '{')"},
      {"{\"a\":[1, 2]}", four,
       "tensor 'a' needs \"dtype\" (string), \"shape\" (array) and \"data_offsets\" ([begin, end])"},
      {"{\"a\":{\"dtype\":\"F32\",\"shape\":[1]}," + meta + "}", four,
       "tensor 'a' needs \"dtype\" (string), \"shape\" (array) and \"data_offsets\" ([begin, end])"},
      {"{\"a\":{\"dtype\":\"BF16\",\"shape\":[2],\"data_offsets\":[0,4]}," + meta + "}", four,
       "tensor 'a' has unsupported dtype 'BF16' (supported: F32, F64, I32, I64, U8, U64)"},
      {"{\"a\":{\"dtype\":\"F32\",\"shape\":[2],\"data_offsets\":[0,4]}," + meta + "}", four,
       "tensor 'a' has shape [2] and dtype F32 (8 bytes) but data_offsets span 4 bytes"},
      {"{\"a\":{\"dtype\":\"F32\",\"shape\":[-1],\"data_offsets\":[0,4]}," + meta + "}", four,
       "tensor 'a' has a shape entry that is not a non-negative integer"},
      {"{\"a\":{\"dtype\":\"U8\",\"shape\":[4294967296,4294967296],\"data_offsets\":[0,4]}," + meta + "}", four,
       "tensor 'a' declares a size that overflows 64 bits"},
      {"{\"a\":{\"dtype\":\"F32\",\"shape\":[1],\"data_offsets\":[4,8]}," + meta + "}", four,
       "tensor 'a' has data_offsets [4, 8) outside the 4-byte payload"},
      {"{\"a\":{\"dtype\":\"U8\",\"shape\":[4],\"data_offsets\":[0,4]},\"b\":{\"dtype\":\"U8\",\"shape\":[2],"
       "\"data_offsets\":[2,4]}," + meta + "}",
       four, "tensor 'b' overlaps the previous tensor's data"},
      {"{\"a\":{\"dtype\":\"U8\",\"shape\":[2],\"data_offsets\":[2,4]}," + meta + "}", four,
       "payload has a hole before tensor 'a'"},
      {"{\"a\":{\"dtype\":\"U8\",\"shape\":[2],\"data_offsets\":[0,2]}," + meta + "}", four,
       "payload has 2 bytes after the last tensor"},
      {"{\"a\":{\"dtype\":\"U8\",\"shape\":[4],\"data_offsets\":[0,4]}}", four, "__metadata__.crc32 is missing"},
      {"{\"a\":{\"dtype\":\"U8\",\"shape\":[4],\"data_offsets\":[0,4]},\"__metadata__\":{\"crc32\":5}}", four,
       "__metadata__.crc32 is not a string"},
  };
  for (const Case& c : cases) {
    WriteRaw(path, c.header, c.payload);
    EXPECT_EQ(ErrorOf(path), path + ": " + c.message) << c.header;
  }
  // The well-formed variant of the same file, signed, is accepted (so the cases above fail for their stated reason).
  WriteSigned(path, "{\"a\":{\"dtype\":\"U8\",\"shape\":[4],\"data_offsets\":[0,4]},\"__metadata__\":{\"crc32\":\"00000000\"}}",
              four);
  EXPECT_EQ(SafetensorsFile::Read(path).Get<std::uint8_t>("a"), std::vector<std::uint8_t>(4, 0));
}

TEST(SafetensorsTest, ANameGivenTwiceIsRefusedWhetherTheEntriesAgreeOrNot) {
  // The JSON parser keeps one of two equal keys, so both files read as one tensor: the identical pair was accepted,
  // and the differing pair failed later as "payload has a hole". Signed, so only the duplicate can be the reason.
  const std::string path = (testing::TempDir() / "twice.safetensors").string();
  const std::vector<unsigned char> four(4, 0);
  const std::string meta = "\"__metadata__\":{\"crc32\":\"00000000\"}";
  const std::string a4 = "{\"dtype\":\"U8\",\"shape\":[4],\"data_offsets\":[0,4]}";
  const std::string a2 = "{\"dtype\":\"U8\",\"shape\":[2],\"data_offsets\":[2,4]}";
  for (const std::string& second : {a4, a2}) {
    WriteSigned(path, "{\"a\":" + a4 + ",\"a\":" + second + "," + meta + "}", four);
    EXPECT_EQ(ErrorOf(path), path + ": duplicate tensor name 'a'") << second;
  }
  WriteSigned(path, "{\"a\":" + a4 + ",\"__metadata__\":{\"k\":\"1\",\"k\":\"2\",\"crc32\":\"00000000\"}}", four);
  EXPECT_EQ(ErrorOf(path), path + ": duplicate metadata key 'k'");
  WriteSigned(path, "{\"a\":{\"dtype\":\"U8\",\"dtype\":\"U8\",\"shape\":[4],\"data_offsets\":[0,4]}," + meta + "}",
              four);
  EXPECT_EQ(ErrorOf(path), path + ": tensor 'a' has the field \"dtype\" twice");
}

TEST(SafetensorsTest, AHeaderNestedDeeperThanASafetensorsHeaderIsRefused) {
  const std::string path = (testing::TempDir() / "deep.safetensors").string();
  WriteRaw(path, "{\"a\":" + std::string(100000, '[') + std::string(100000, ']') + "}",
           std::vector<unsigned char>(4, 0));
  EXPECT_EQ(ErrorOf(path), path + ": header is not a safetensors header: nested deeper than 8 levels");
}

TEST(SafetensorsTest, HugeDeclaredHeaderIsRejectedWithoutAllocating) {
  const std::string path = (testing::TempDir() / "huge.safetensors").string();
  std::vector<unsigned char> bytes(16, '{');
  const std::uint64_t n = 1ull << 62;
  std::memcpy(bytes.data(), &n, 8);
  WriteBytes(path, bytes);
  EXPECT_EQ(ErrorOf(path), path + ": header length 4611686018427387904 exceeds the 100000000-byte limit");
}

TEST(SafetensorsTest, WriterRejectsReservedAndDuplicateNames) {
  const std::string path = (testing::TempDir() / "w.safetensors").string();
  const std::vector<float> f{1.0f};
  EXPECT_THROW(WriteSafetensors(path, {TensorToWrite::Of<float>("a", {1}, f), TensorToWrite::Of<float>("a", {1}, f)},
                                {}),
               std::invalid_argument);
  EXPECT_THROW(WriteSafetensors(path, {TensorToWrite::Of<float>("a", {1}, f)}, {{"crc32", "0"}}),
               std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(path));
}

// Debian's numpy lives under the system interpreter, which a user's PATH may shadow (pyenv, venvs).
std::string PythonWithNumpy() {
  for (const char* py : {"python3", "/usr/bin/python3"}) {
    if (std::system((std::string(py) + " -c 'import numpy' > /dev/null 2>&1").c_str()) == 0) return py;
  }
  return {};
}

TEST(SafetensorsTest, NumpyAloneCanReadTheFile) {
  const std::string python = PythonWithNumpy();
  if (python.empty()) GTEST_SKIP() << "no python3 with numpy (tools/setup-deps installs python3-numpy)";
  const std::string dir = testing::TempDir().string();
  const std::string path = dir + "/net.safetensors";
  const ActorCritic net(ActorCriticConfig{}, 5);
  SaveParameters(path, net);
  const TensorSlot& t = net.tensor("action_net.weight");
  const float expect = net.params()[t.offset + 64 * 2 + 3];  // row 2, column 3 of [7, 64]
  double expect_sum = 0;
  for (const float p : net.params()) expect_sum += p;
  // The script checks what a reader without our code can check: the header, the CRC over the file, that the
  // tensors tile the payload, and one element read back through numpy's own reshape.
  const std::string script = dir + "/read.py";
  std::ofstream(script) << "import json, struct, sys, zlib, numpy as np\n"
                           "b = open(sys.argv[1], 'rb').read()\n"
                           "n = struct.unpack('<Q', b[:8])[0]\n"
                           "h = json.loads(b[8:8 + n])\n"
                           "meta = h.pop('__metadata__')\n"
                           // What the safetensors package enforces on top: string-to-string metadata, known dtypes.
                           "assert all(isinstance(k, str) and isinstance(v, str) for k, v in meta.items())\n"
                           "payload = b[8 + n:]\n"
                           "i = 8 + b[8:8 + n].index(b'\"crc32\":\"') + 9\n"
                           "assert int(meta['crc32'], 16) == zlib.crc32(b[:i] + b'00000000' + b[i + 8:]), 'crc32'\n"
                           "spans = sorted(e['data_offsets'] for e in h.values())\n"
                           "assert spans[0][0] == 0 and spans[-1][1] == len(payload), 'coverage'\n"
                           "assert all(a[1] == b[0] for a, b in zip(spans, spans[1:])), 'gaps'\n"
                           "total = 0.0\n"
                           "for e in h.values():\n"
                           "    lo, hi = e['data_offsets']\n"
                           "    assert e['dtype'] == 'F32', e['dtype']\n"
                           "    a = np.frombuffer(payload[lo:hi], dtype='<f4').reshape(e['shape'])\n"
                           "    total += float(a.astype(np.float64).sum())\n"
                           "e = h['action_net.weight']\n"
                           "lo, hi = e['data_offsets']\n"
                           "a = np.frombuffer(payload[lo:hi], dtype='<f4').reshape(e['shape'])\n"
                           "print(len(h), repr(float(a[2, 3])), repr(total))\n";
  const std::string out = dir + "/out.txt";
  ASSERT_EQ(std::system((python + " " + script + " " + path + " > " + out).c_str()), 0);
  std::size_t tensors = 0;
  double got = 0, sum = 0;
  std::ifstream(out) >> tensors >> got >> sum;
  EXPECT_EQ(tensors, net.tensors().size());
  EXPECT_EQ(static_cast<float>(got), expect);
  EXPECT_NEAR(sum, expect_sum, 1e-9 * (1 + std::abs(expect_sum)));
}

}  // namespace
}  // namespace gridppo::nn

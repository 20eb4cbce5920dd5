// safetensors files: named tensors <-> one file on disk.
//
// Layout (https://github.com/huggingface/safetensors): 8-byte little-endian u64 N, then N bytes of JSON header,
// then the payload. The header maps each tensor name to {"dtype", "shape", "data_offsets": [begin, end)} with
// offsets relative to the payload; tensors are stored back to back, little-endian, row-major (PyTorch order).
// "__metadata__" is a string->string map; gridppo always writes "crc32" and "format": "pt", plus whatever the caller
// adds (e.g. "config": the network's JSON config). "crc32" is 8 lowercase hex digits: the zlib CRC32 of the whole
// file (length word, header, payload) with those 8 digits read as "00000000". The field is printed exactly as
// `"crc32":"<digits>"`, once, so a reader finds the digits without re-serializing the JSON (in Python:
// h = b[8:8+n]; i = h.index(b'"crc32":"') + 9; zlib.crc32(b[:8+i] + b'00000000' + b[8+i+8:])). Header and payload
// are signed as one: an edited config, shape or data_offsets fails the check like a flipped payload bit. Files
// whose CRC covers only the payload (written before the header was signed) are refused with a message saying so.
// The header is space-padded to a multiple of 8 bytes so numpy can view every tensor in place. Such a file is
// read by the safetensors package and by plain numpy (np.frombuffer at 8 + N + begin).
//
// Writing is atomic (nn/atomic_file.h: temp file in the same directory, fsync, rename over the target, fsync the
// directory): a crash leaves the old file or the new one, never half of one. Reading validates everything. Both
// throw CheckpointError (message "<path>: <what is wrong>") instead of crashing or loading garbage.
// Stateless functions and an immutable reader object; safe from any thread.
#pragma once
#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace gridppo::nn {

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class DType { kF32, kF64, kI32, kI64, kU8, kU64 };
std::string_view ToString(DType dtype);  // "F32", "F64", "I32", "I64", "U8", "U64"
std::size_t SizeOf(DType dtype);

template <typename T> constexpr DType DTypeOf();
template <> constexpr DType DTypeOf<float>() { return DType::kF32; }
template <> constexpr DType DTypeOf<double>() { return DType::kF64; }
template <> constexpr DType DTypeOf<std::int32_t>() { return DType::kI32; }
template <> constexpr DType DTypeOf<std::int64_t>() { return DType::kI64; }
template <> constexpr DType DTypeOf<std::uint8_t>() { return DType::kU8; }
template <> constexpr DType DTypeOf<std::uint64_t>() { return DType::kU64; }

// A tensor to write: borrowed bytes (product(shape) * SizeOf(dtype) of them).
struct TensorToWrite {
  std::string name;
  DType dtype = DType::kF32;
  std::vector<std::int64_t> shape;
  const void* data = nullptr;

  template <typename T>
  static TensorToWrite Of(std::string name, std::vector<std::int64_t> shape, std::span<const T> values) {
    return {std::move(name), DTypeOf<T>(), std::move(shape), values.data()};
  }
};

// Throws CheckpointError on I/O failure or a header larger than the reader's 100 MB limit, std::invalid_argument on duplicate names or a "__metadata__" tensor name,
// or metadata keys "crc32"/"format" (reserved).
void WriteSafetensors(const std::string& path, const std::vector<TensorToWrite>& tensors,
                      const std::map<std::string, std::string>& metadata);

// A fully validated file held in memory.
class SafetensorsFile {
 public:
  struct Entry {
    DType dtype;
    std::vector<std::int64_t> shape;
    std::size_t begin = 0, end = 0;  // payload byte range
  };

  // Throws CheckpointError ("<path>: ...") for: a missing/unreadable file, or one that is not a regular file or is
  // larger than nn::kMaxCheckpointBytes (nn/user_file.h); fewer than 8 bytes; no '{' at byte 8; a header length
  // larger than the rest of the file or than 100 MB; invalid JSON; a malformed entry; unknown dtype; shape x dtype
  // size disagreeing with the offsets (or overflowing); offsets out of range, overlapping or leaving holes;
  // a missing, repeated or mismatching __metadata__.crc32 (over header and payload).
  static SafetensorsFile Read(const std::string& path);
  // Read's first half: the file's bytes (nn::ReadUserFile's checks, as CheckpointError), unparsed.
  static std::vector<unsigned char> ReadBytes(const std::string& path);
  // The same checks on bytes already in memory; `name` stands for the path in messages.
  static SafetensorsFile Parse(std::vector<unsigned char> bytes, const std::string& name);

  const std::string& path() const { return path_; }
  const std::map<std::string, std::string>& metadata() const { return metadata_; }
  const std::map<std::string, Entry>& entries() const { return entries_; }
  bool Has(const std::string& name) const { return entries_.count(name) != 0; }

  // The tensor's values; throws CheckpointError if missing, of another dtype, or (when `shape` is given) of
  // another shape: "<path>: tensor 'x' has shape [7, 64] but [5, 64] was expected".
  template <typename T>
  std::vector<T> Get(const std::string& name, const std::vector<std::int64_t>* shape = nullptr) const {
    const Entry& e = Require(name, DTypeOf<T>(), shape);
    std::vector<T> out((e.end - e.begin) / sizeof(T));
    CopyOut(e, out.data());
    return out;
  }
  // Copies into dst (exactly product(shape) elements); same checks as Get.
  template <typename T>
  void CopyTo(const std::string& name, const std::vector<std::int64_t>& shape, T* dst) const {
    CopyOut(Require(name, DTypeOf<T>(), &shape), dst);
  }

 private:
  const Entry& Require(const std::string& name, DType dtype, const std::vector<std::int64_t>* shape) const;
  void CopyOut(const Entry& e, void* dst) const;

  std::string path_;
  std::map<std::string, std::string> metadata_;
  std::map<std::string, Entry> entries_;
  std::vector<unsigned char> payload_;
};

// False when the bytes cannot be a safetensors file: 9 bytes or more and no '{' where the JSON header begins (a
// PNG, a ZIP, a text file). Shorter inputs are left to Parse's "truncated" message.
bool HasSafetensorsHeader(std::span<const unsigned char> bytes);

std::string ShapeString(const std::vector<std::int64_t>& shape);  // "[7, 64]"

}  // namespace gridppo::nn

// safetensors reader/writer; see safetensors.h for the format and the guarantees.
#include "nn/safetensors.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "nn/atomic_file.h"
#include "nn/user_file.h"
#include "engine/base/json_dom.h"

namespace gridppo::nn {
namespace {

static_assert(std::endian::native == std::endian::little, "safetensors payloads are little-endian");

constexpr std::uint64_t kMaxHeaderBytes = 100'000'000;  // the safetensors package's own limit
// A header is {name: {dtype, shape: [...], data_offsets: [...]}, __metadata__: {...}}: 3 levels.
constexpr int kMaxHeaderNesting = 8;

std::uint32_t Crc32(std::uint32_t crc, const unsigned char* data, std::size_t n) {
  while (n > 0) {
    const uInt chunk = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    crc = static_cast<std::uint32_t>(crc32(crc, data, chunk));
    data += chunk;
    n -= chunk;
  }
  return crc;
}
std::uint32_t Crc32(const unsigned char* data, std::size_t n) { return Crc32(0, data, n); }

// The CRC field as the writer prints it: the one place in the header where these bytes can occur unescaped (inside
// a JSON string a quote is always escaped), so the signed bytes are found without re-serializing the JSON.
constexpr std::string_view kCrcField = "\"crc32\":\"";
constexpr std::string_view kCrcPlaceholder = "00000000";

// CRC32 of the whole file with the 8 hex digits of the CRC field read as '0's: the length word, the header (every
// tensor's dtype, shape and data_offsets, all metadata) and the payload, signed as one.
std::uint32_t FileCrc(const unsigned char* file, std::size_t header_end, std::size_t digits_at,
                      const unsigned char* payload, std::size_t payload_size) {
  std::uint32_t crc = Crc32(0, file, digits_at);
  crc = Crc32(crc, reinterpret_cast<const unsigned char*>(kCrcPlaceholder.data()), kCrcPlaceholder.size());
  crc = Crc32(crc, file + digits_at + 8, header_end - digits_at - 8);
  return Crc32(crc, payload, payload_size);
}

std::string Hex8(std::uint32_t v) {
  char buf[9];
  std::snprintf(buf, sizeof buf, "%08x", v);
  return buf;
}

bool ParseDType(const std::string& s, DType* out) {
  static const std::pair<const char*, DType> kAll[] = {{"F32", DType::kF32}, {"F64", DType::kF64},
                                                       {"I32", DType::kI32}, {"I64", DType::kI64},
                                                       {"U8", DType::kU8},   {"U64", DType::kU64}};
  for (const auto& [name, d] : kAll) {
    if (s == name) {
      *out = d;
      return true;
    }
  }
  return false;
}

[[noreturn]] void Fail(const std::string& path, const std::string& what) { throw CheckpointError(path + ": " + what); }

}  // namespace

std::string_view ToString(DType dtype) {
  switch (dtype) {
    case DType::kF32: return "F32";
    case DType::kF64: return "F64";
    case DType::kI32: return "I32";
    case DType::kI64: return "I64";
    case DType::kU8: return "U8";
    case DType::kU64: return "U64";
  }
  return "?";
}

std::size_t SizeOf(DType dtype) {
  switch (dtype) {
    case DType::kF32: case DType::kI32: return 4;
    case DType::kF64: case DType::kI64: case DType::kU64: return 8;
    case DType::kU8: return 1;
  }
  return 0;
}

std::string ShapeString(const std::vector<std::int64_t>& shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

void WriteSafetensors(const std::string& path, const std::vector<TensorToWrite>& tensors,
                      const std::map<std::string, std::string>& metadata) {
  for (const char* reserved : {"crc32", "format"}) {
    if (metadata.count(reserved)) {
      throw std::invalid_argument(std::string("safetensors metadata key '") + reserved + "' is reserved");
    }
  }
  // The metadata alone may already exceed what the reader accepts: refuse before printing it.
  std::size_t metadata_bytes = 0;
  for (const auto& [key, value] : metadata) metadata_bytes += key.size() + value.size();
  if (metadata_bytes > kMaxHeaderBytes) {
    throw CheckpointError(path + ": header of more than " + std::to_string(metadata_bytes) + " bytes exceeds the " +
                          std::to_string(kMaxHeaderBytes) + "-byte limit of the reader");
  }
  std::set<std::string> names;
  std::size_t payload_bytes = 0;
  std::vector<std::size_t> sizes;
  for (const TensorToWrite& t : tensors) {
    if (t.name == "__metadata__" || !names.insert(t.name).second) {
      throw std::invalid_argument("safetensors tensor name '" + t.name + "' is duplicated or reserved");
    }
    std::size_t n = SizeOf(t.dtype);
    for (std::int64_t d : t.shape) {
      if (d < 0) throw std::invalid_argument("safetensors tensor '" + t.name + "' has a negative dimension");
      n *= static_cast<std::size_t>(d);
    }
    sizes.push_back(n);
    payload_bytes += n;
  }
  std::vector<unsigned char> payload(payload_bytes);
  nlohmann::json header = nlohmann::json::object();
  std::size_t offset = 0;
  for (std::size_t i = 0; i < tensors.size(); ++i) {
    if (sizes[i] > 0) std::memcpy(payload.data() + offset, tensors[i].data, sizes[i]);
    header[tensors[i].name] = {{"dtype", std::string(ToString(tensors[i].dtype))},
                               {"shape", tensors[i].shape},
                               {"data_offsets", {offset, offset + sizes[i]}}};
    offset += sizes[i];
  }
  nlohmann::json meta(metadata);
  meta["crc32"] = std::string(kCrcPlaceholder);
  meta["format"] = "pt";
  header["__metadata__"] = meta;
  std::string header_text = header.dump();
  header_text.append((8 - header_text.size() % 8) % 8, ' ');
  if (header_text.size() > kMaxHeaderBytes) {  // the reader would refuse it: fail the write, not the next read
    throw CheckpointError(path + ": header of " + std::to_string(header_text.size()) + " bytes exceeds the " +
                          std::to_string(kMaxHeaderBytes) + "-byte limit of the reader");
  }
  unsigned char len_bytes[8];
  std::uint64_t len = header_text.size();
  std::memcpy(len_bytes, &len, 8);
  // Sign length, header and payload as one, then write the digits over the placeholder.
  const std::size_t field = header_text.find(kCrcField);
  const std::size_t digits = field + kCrcField.size();
  std::vector<unsigned char> head(len_bytes, len_bytes + 8);
  head.insert(head.end(), header_text.begin(), header_text.end());
  const std::uint32_t crc = FileCrc(head.data(), head.size(), 8 + digits, payload.data(), payload.size());
  header_text.replace(digits, 8, Hex8(crc));

  const std::span<const char> len_piece(reinterpret_cast<const char*>(len_bytes), 8);
  const std::span<const char> payload_piece(reinterpret_cast<const char*>(payload.data()), payload.size());
  try {
    WriteFileAtomically(path, {len_piece, std::span<const char>(header_text), payload_piece});
  } catch (const FileWriteError& e) {
    throw CheckpointError(e.what());
  }
}

bool HasSafetensorsHeader(std::span<const unsigned char> bytes) { return bytes.size() < 9 || bytes[8] == '{'; }

std::vector<unsigned char> SafetensorsFile::ReadBytes(const std::string& path) {
  try {
    const std::string text = ReadUserFile(path, kMaxCheckpointBytes, "checkpoint");
    return std::vector<unsigned char>(text.begin(), text.end());
  } catch (const FileReadError& e) {
    throw CheckpointError(e.what());
  }
}

SafetensorsFile SafetensorsFile::Read(const std::string& path) { return Parse(ReadBytes(path), path); }

SafetensorsFile SafetensorsFile::Parse(std::vector<unsigned char> bytes, const std::string& path) {
  SafetensorsFile f;
  f.path_ = path;
  if (bytes.size() < 8) {
    Fail(path, "truncated: " + std::to_string(bytes.size()) + " bytes, less than the 8-byte header length");
  }
  if (!HasSafetensorsHeader(bytes)) {
    Fail(path, "not a safetensors file (its JSON header would start at byte 8, which is " +
                   std::to_string(bytes[8]) + ", not '{')");
  }
  std::uint64_t header_len = 0;
  std::memcpy(&header_len, bytes.data(), 8);
  const std::uint64_t rest = bytes.size() - 8;
  if (header_len > kMaxHeaderBytes) {
    Fail(path, "header length " + std::to_string(header_len) + " exceeds the 100000000-byte limit");
  }
  if (header_len > rest) {
    Fail(path, "truncated: header length " + std::to_string(header_len) + " but only " + std::to_string(rest) +
                   " bytes follow");
  }
  // Up to 100 MB of JSON: freed without allocating whatever way this ends (engine/base/json_dom.h). A name given twice
  // would be merged by the parser (the last one wins), so it is refused here, as the reader of any other
  // safetensors library would see a different file.
  support::OwnedJson<nlohmann::json> owned;
  nlohmann::json& header = owned.value;
  const support::DuplicateKeyHandler on_duplicate = [&path](const std::string& key,
                                                            const std::vector<std::string>& enclosing) {
    if (enclosing.empty()) Fail(path, "duplicate tensor name '" + key + "'");
    if (enclosing.size() == 1 && enclosing[0] == "__metadata__") Fail(path, "duplicate metadata key '" + key + "'");
    Fail(path, "tensor '" + enclosing[0] + "' has the field \"" + key + "\" twice");
  };
  try {
    support::ParseInto(header, bytes.begin() + 8, bytes.begin() + 8 + static_cast<std::ptrdiff_t>(header_len),
                       kMaxHeaderNesting, &on_duplicate);
  } catch (const nlohmann::json::exception&) {
    Fail(path, "header is not valid JSON");
  } catch (const support::NestingError& e) {
    Fail(path, std::string("header is not a safetensors header: ") + e.what());
  }
  if (!header.is_object()) Fail(path, "header is not a JSON object");
  const std::size_t payload_size = static_cast<std::size_t>(rest - header_len);

  std::vector<std::pair<std::size_t, std::string>> by_begin;
  for (auto it = header.begin(); it != header.end(); ++it) {
    const std::string& name = it.key();
    const nlohmann::json& v = it.value();
    if (name == "__metadata__") {
      if (!v.is_object()) Fail(path, "__metadata__ is not a JSON object");
      for (auto m = v.begin(); m != v.end(); ++m) {
        if (!m.value().is_string()) Fail(path, "__metadata__." + m.key() + " is not a string");
        f.metadata_[m.key()] = m.value().get<std::string>();
      }
      continue;
    }
    const std::string where = "tensor '" + name + "'";
    if (!v.is_object() || !v.contains("dtype") || !v.contains("shape") || !v.contains("data_offsets") ||
        !v["dtype"].is_string() || !v["shape"].is_array() || !v["data_offsets"].is_array() ||
        v["data_offsets"].size() != 2) {
      Fail(path, where + " needs \"dtype\" (string), \"shape\" (array) and \"data_offsets\" ([begin, end])");
    }
    Entry e;
    if (!ParseDType(v["dtype"].get<std::string>(), &e.dtype)) {
      Fail(path, where + " has unsupported dtype '" + v["dtype"].get<std::string>() +
                     "' (supported: F32, F64, I32, I64, U8, U64)");
    }
    std::uint64_t bytes_needed = SizeOf(e.dtype);
    for (const nlohmann::json& d : v["shape"]) {
      if (!d.is_number_unsigned()) Fail(path, where + " has a shape entry that is not a non-negative integer");
      const std::uint64_t dim = d.get<std::uint64_t>();
      if (dim != 0 && bytes_needed > std::numeric_limits<std::uint64_t>::max() / dim) {
        Fail(path, where + " declares a size that overflows 64 bits");
      }
      bytes_needed *= dim;
      e.shape.push_back(static_cast<std::int64_t>(dim));
    }
    if (e.shape.empty()) bytes_needed = SizeOf(e.dtype);  // a scalar holds one element
    for (const nlohmann::json& o : v["data_offsets"]) {
      if (!o.is_number_unsigned()) Fail(path, where + " has data_offsets that are not non-negative integers");
    }
    const std::uint64_t begin = v["data_offsets"][0].get<std::uint64_t>();
    const std::uint64_t end = v["data_offsets"][1].get<std::uint64_t>();
    if (begin > end || end > payload_size) {
      Fail(path, where + " has data_offsets [" + std::to_string(begin) + ", " + std::to_string(end) +
                     ") outside the " + std::to_string(payload_size) + "-byte payload");
    }
    if (end - begin != bytes_needed) {
      Fail(path, where + " has shape " + ShapeString(e.shape) + " and dtype " + std::string(ToString(e.dtype)) +
                     " (" + std::to_string(bytes_needed) + " bytes) but data_offsets span " +
                     std::to_string(end - begin) + " bytes");
    }
    e.begin = static_cast<std::size_t>(begin);
    e.end = static_cast<std::size_t>(end);
    by_begin.emplace_back(e.begin, name);
    f.entries_.emplace(name, std::move(e));
  }
  // Tensors must tile the payload exactly: no overlap (aliasing) and no hole (unaccounted bytes).
  std::sort(by_begin.begin(), by_begin.end(), [&f](const auto& a, const auto& b) {
    return a.first != b.first ? a.first < b.first : f.entries_.at(a.second).end < f.entries_.at(b.second).end;
  });
  std::size_t cursor = 0;
  for (const auto& [begin, name] : by_begin) {
    if (begin < cursor) Fail(path, "tensor '" + name + "' overlaps the previous tensor's data");
    if (begin > cursor) Fail(path, "payload has a hole before tensor '" + name + "'");
    cursor = f.entries_.at(name).end;
  }
  if (cursor != payload_size) {
    Fail(path, "payload has " + std::to_string(payload_size - cursor) + " bytes after the last tensor");
  }
  f.payload_.assign(bytes.begin() + 8 + static_cast<std::ptrdiff_t>(header_len), bytes.end());
  const auto crc = f.metadata_.find("crc32");
  if (crc == f.metadata_.end()) Fail(path, "__metadata__.crc32 is missing");
  // The CRC field exactly once, as the writer prints it; then the digits are the ones the JSON gave.
  const std::string_view header_text(reinterpret_cast<const char*>(bytes.data()) + 8, header_len);
  const std::size_t field = header_text.find(kCrcField);
  if (field == std::string_view::npos || header_text.find(kCrcField, field + 1) != std::string_view::npos ||
      crc->second.size() != 8 || header_text.substr(field + kCrcField.size(), 9) != crc->second + "\"") {
    Fail(path, "__metadata__.crc32 must appear once, as 8 hex digits");
  }
  const std::string actual = Hex8(FileCrc(bytes.data(), 8 + header_len, 8 + field + kCrcField.size(),
                                          f.payload_.data(), f.payload_.size()));
#ifndef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION  // fuzzers cannot forge a CRC; let them reach the checks behind it
  if (crc->second != actual) {
    if (crc->second == Hex8(Crc32(f.payload_.data(), f.payload_.size()))) {
      Fail(path, "its CRC32 covers only the payload, as in checkpoints of format gridppo-checkpoint-1 and "
                 "parameter files written before the header was signed; this version refuses them because their "
                 "header (config, shapes, offsets) is unprotected: train again, or read it with the gridppo that "
                 "wrote it");
    }
    Fail(path, "CRC32 of header and payload is " + actual + " but the header says " + crc->second +
                   " (the file was corrupted or edited)");
  }
#endif
  return f;
}

const SafetensorsFile::Entry& SafetensorsFile::Require(const std::string& name, DType dtype,
                                                       const std::vector<std::int64_t>* shape) const {
  const auto it = entries_.find(name);
  if (it == entries_.end()) Fail(path_, "tensor '" + name + "' is missing");
  if (it->second.dtype != dtype) {
    Fail(path_, "tensor '" + name + "' has dtype " + std::string(ToString(it->second.dtype)) + " but " +
                    std::string(ToString(dtype)) + " was expected");
  }
  if (shape != nullptr && it->second.shape != *shape) {
    Fail(path_, "tensor '" + name + "' has shape " + ShapeString(it->second.shape) + " but " + ShapeString(*shape) +
                    " was expected");
  }
  return it->second;
}

void SafetensorsFile::CopyOut(const Entry& e, void* dst) const {
  if (e.end > e.begin) std::memcpy(dst, payload_.data() + e.begin, e.end - e.begin);
}

}  // namespace gridppo::nn

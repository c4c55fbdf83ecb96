#include "codegen/io/safetensors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "codegen/io/input_file.hpp"
#include "codegen/io/load_error.hpp"

namespace sqhoi::codegen {
namespace {

using nlohmann::json;

constexpr uint64_t kMaxHeaderBytes = 100u << 20;  // the format's own limit
// Far above any sqhoi checkpoint (paper fp32: 0.2 GB) or clip; what a desktop can hold.
constexpr int64_t kMaxSafetensorsBytes = int64_t{16} << 30;

int64_t DTypeSize(StDType t) { return t == StDType::kU8 ? 1 : 4; }

struct Entry {
  std::string name;
  StDType dtype;
  bool f16;  // stored as F16, loaded as F32 (dtype kF32)
  std::vector<int64_t> shape;
  uint64_t begin, end;
};

// IEEE binary16 -> float; exact (every half value is a float).
float HalfToFloat(uint16_t h) {
  const uint32_t sign = static_cast<uint32_t>(h & 0x8000u) << 16;
  const uint32_t exponent = (h >> 10) & 0x1fu, mantissa = h & 0x3ffu;
  uint32_t bits;
  if (exponent == 0) {  // zero or subnormal: mantissa * 2^-24
    const float magnitude = std::ldexp(static_cast<float>(mantissa), -24);
    return sign ? -magnitude : magnitude;
  }
  if (exponent == 31) bits = sign | 0x7f800000u | (mantissa << 13);  // inf, NaN
  else bits = sign | ((exponent + 112) << 23) | (mantissa << 13);    // rebias 15 -> 127
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

class HeaderReader {
 public:
  explicit HeaderReader(const std::string& source) : source_(source) {}

  [[noreturn]] void Fail(const std::string& name, const std::string& problem) const {
    throw LoadError(source_ + ": tensor '" + name + "': " + problem);
  }

  Entry ReadEntry(const std::string& name, const json& v, uint64_t data_bytes) const {
    if (!v.is_object()) Fail(name, "header entry is not an object");
    for (auto it = v.begin(); it != v.end(); ++it)
      if (it.key() != "dtype" && it.key() != "shape" && it.key() != "data_offsets")
        Fail(name, "unexpected header field '" + it.key() + "'");
    for (const char* field : {"dtype", "shape", "data_offsets"})
      if (!v.contains(field)) Fail(name, std::string("missing header field '") + field + "'");
    Entry e{name, StDType::kF32, false, {}, 0, 0};
    const json& dtype = v["dtype"];
    if (!dtype.is_string()) Fail(name, "dtype is not a string");
    const std::string d = dtype.get<std::string>();
    if (d == "F32") e.dtype = StDType::kF32;
    else if (d == "F16") e.f16 = true;
    else if (d == "U8") e.dtype = StDType::kU8;
    else if (d == "I32") e.dtype = StDType::kI32;
    else Fail(name, "unsupported dtype '" + d + "' (expected F32, F16, U8 or I32)");
    const json& shape = v["shape"];
    if (!shape.is_array()) Fail(name, "shape is not an array");
    uint64_t elements = 1;
    for (const json& dim : shape) {
      if (!dim.is_number_unsigned()) Fail(name, "shape " + JsonPreview(shape) + " has a non-integer or negative dimension");
      const uint64_t n = dim.get<uint64_t>();
      if (n != 0 && elements > (std::numeric_limits<uint64_t>::max() >> 3) / n)
        Fail(name, "shape " + JsonPreview(shape) + " overflows");
      elements *= n;
      e.shape.push_back(static_cast<int64_t>(n));
    }
    const json& offsets = v["data_offsets"];
    if (!offsets.is_array() || offsets.size() != 2 || !offsets[0].is_number_unsigned() ||
        !offsets[1].is_number_unsigned())
      Fail(name, "data_offsets must be [begin, end] non-negative integers, found " + JsonPreview(offsets));
    e.begin = offsets[0].get<uint64_t>();
    e.end = offsets[1].get<uint64_t>();
    if (e.begin > e.end) Fail(name, "data_offsets " + JsonPreview(offsets) + ": begin after end");
    if (e.end > data_bytes)
      Fail(name, "data_offsets " + JsonPreview(offsets) + " out of bounds: data section has " +
                     std::to_string(data_bytes) + " bytes");
    const uint64_t expected = elements * static_cast<uint64_t>(e.f16 ? 2 : DTypeSize(e.dtype));
    if (expected != e.end - e.begin)
      Fail(name, "shape " + JsonPreview(shape) + " x " + d + " is " + std::to_string(expected) +
                     " bytes but data_offsets span " + std::to_string(e.end - e.begin));
    return e;
  }

 private:
  std::string source_;
};

// Parses the header JSON, rejecting duplicate top-level names (json would keep the last).
json ParseHeader(const std::string& text, const std::string& source) {
  std::set<std::string> names;
  std::string duplicate;
  auto callback = [&](int depth, json::parse_event_t event, json& parsed) {
    if (depth >= kMaxJsonDepth)
      throw LoadError(source + ": header JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    if (depth == 1 && event == json::parse_event_t::key) {
      const auto key = parsed.get<std::string>();
      if (!names.insert(key).second && duplicate.empty()) duplicate = key;
    }
    return true;
  };
  json header;
  try {
    header = json::parse(text, callback);
  } catch (const json::exception& e) {  // syntax, invalid UTF-8, depth
    throw LoadError(source + ": header is not valid JSON: " + e.what());
  }
  if (!duplicate.empty()) throw LoadError(source + ": tensor '" + duplicate + "': duplicate name in header");
  if (!header.is_object()) throw LoadError(source + ": header is not a JSON object");
  return header;
}

}  // namespace

const char* StDTypeName(StDType t) {
  switch (t) {
    case StDType::kF32: return "F32";
    case StDType::kU8: return "U8";
    case StDType::kI32: return "I32";
  }
  return "?";
}

int64_t StTensor::elements() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

const StTensor& Safetensors::at(const std::string& name) const {
  auto it = tensors.find(name);
  if (it == tensors.end()) throw LoadError(source + ": tensor '" + name + "': missing");
  return it->second;
}

const std::vector<float>& Safetensors::f32(const std::string& name) const {
  const StTensor& t = at(name);
  if (t.dtype != StDType::kF32)
    throw LoadError(source + ": tensor '" + name + "': expected dtype F32, found " + StDTypeName(t.dtype));
  return t.f32;
}

Safetensors ParseSafetensors(const std::vector<uint8_t>& file, const std::string& source) {
  if (file.size() < 8)
    throw LoadError(source + ": file has " + std::to_string(file.size()) +
                    " bytes, shorter than the 8-byte header length");
  uint64_t header_bytes = 0;
  for (int i = 7; i >= 0; --i) header_bytes = (header_bytes << 8) | file[static_cast<size_t>(i)];
  if (header_bytes > kMaxHeaderBytes || header_bytes > file.size() - 8)
    throw LoadError(source + ": header length " + std::to_string(header_bytes) +
                    " exceeds the file (" + std::to_string(file.size() - 8) + " bytes after the length)");
  const std::string text(reinterpret_cast<const char*>(file.data()) + 8, header_bytes);
  const json header = ParseHeader(text, source);
  const uint64_t data_start = 8 + header_bytes;
  const uint64_t data_bytes = file.size() - data_start;

  Safetensors st;
  st.source = source;
  HeaderReader reader(source);
  std::vector<Entry> entries;
  for (auto it = header.begin(); it != header.end(); ++it) {
    if (it.key() == "__metadata__") {
      if (!it.value().is_object()) throw LoadError(source + ": __metadata__ is not an object");
      for (auto m = it.value().begin(); m != it.value().end(); ++m) {
        if (!m.value().is_string())
          throw LoadError(source + ": __metadata__ '" + m.key() + "' is not a string");
        st.metadata[m.key()] = m.value().get<std::string>();
      }
      continue;
    }
    if (it.key().empty()) throw LoadError(source + ": tensor with an empty name");
    entries.push_back(reader.ReadEntry(it.key(), it.value(), data_bytes));
  }
  std::vector<const Entry*> by_offset;
  for (const Entry& e : entries) by_offset.push_back(&e);
  std::sort(by_offset.begin(), by_offset.end(), [](const Entry* a, const Entry* b) {
    return a->begin != b->begin ? a->begin < b->begin : a->end < b->end;
  });
  uint64_t covered = 0;
  const Entry* previous = nullptr;
  for (const Entry* e : by_offset) {
    if (e->begin < covered)
      reader.Fail(e->name, "byte range [" + std::to_string(e->begin) + ", " + std::to_string(e->end) +
                               ") overlaps tensor '" + previous->name + "'");
    if (e->begin > covered)
      reader.Fail(e->name, "gap of " + std::to_string(e->begin - covered) +
                               " unindexed bytes before its data at offset " + std::to_string(e->begin));
    covered = e->end;
    previous = e;
  }
  if (covered != data_bytes)
    throw LoadError(source + ": " + std::to_string(data_bytes - covered) +
                    " trailing bytes after the last tensor's data");

  for (const Entry& e : entries) {
    StTensor t;
    t.dtype = e.dtype;
    t.shape = e.shape;
    const uint8_t* src = file.data() + data_start + e.begin;
    const size_t n = static_cast<size_t>(t.elements());
    switch (e.dtype) {
      case StDType::kF32:
        t.f32.resize(n);
        if (e.f16) {
          for (size_t i = 0; i < n; ++i) t.f32[i] = HalfToFloat(static_cast<uint16_t>(src[2 * i] | src[2 * i + 1] << 8));
        } else if (n) {
          std::memcpy(t.f32.data(), src, n * 4);
        }
        for (size_t i = 0; i < n; ++i)
          if (!std::isfinite(t.f32[i]))
            reader.Fail(e.name, "non-finite value " + std::to_string(t.f32[i]) + " at element " + std::to_string(i));
        break;
      case StDType::kU8: t.u8.assign(src, src + n); break;
      case StDType::kI32:
        t.i32.resize(n);
        if (n) std::memcpy(t.i32.data(), src, n * 4);
        break;
    }
    st.tensors.emplace(e.name, std::move(t));
  }
  return st;
}

Safetensors LoadSafetensors(const std::string& path) {
  const uint64_t size = CheckInputFile(path, kMaxSafetensorsBytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LoadError(path + ": cannot open");
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size)))
    throw LoadError(path + ": read failed");
  return ParseSafetensors(bytes, path);
}

std::vector<uint8_t> SerializeSafetensors(const Safetensors& st) {
  json header = json::object();
  if (!st.metadata.empty()) header["__metadata__"] = st.metadata;
  uint64_t offset = 0;
  for (const auto& [name, t] : st.tensors) {
    const size_t held = t.dtype == StDType::kF32 ? t.f32.size() : t.dtype == StDType::kU8 ? t.u8.size() : t.i32.size();
    if (held != static_cast<size_t>(t.elements()))
      throw LoadError(st.source + ": tensor '" + name + "': holds " + std::to_string(held) +
                      " values but its shape has " + std::to_string(t.elements()));
    const uint64_t bytes = static_cast<uint64_t>(t.elements() * DTypeSize(t.dtype));
    header[name] = {{"dtype", StDTypeName(t.dtype)}, {"shape", t.shape},
                    {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
  }
  std::string text = header.dump();
  while (text.size() % 8 != 0) text.push_back(' ');
  std::vector<uint8_t> out(8 + text.size() + offset);
  for (int i = 0; i < 8; ++i) out[static_cast<size_t>(i)] = static_cast<uint8_t>(text.size() >> (8 * i));
  std::memcpy(out.data() + 8, text.data(), text.size());
  uint8_t* dst = out.data() + 8 + text.size();
  for (const auto& [name, t] : st.tensors) {
    const void* p = t.dtype == StDType::kF32  ? static_cast<const void*>(t.f32.data())
                    : t.dtype == StDType::kU8 ? static_cast<const void*>(t.u8.data())
                                              : static_cast<const void*>(t.i32.data());
    const size_t bytes = static_cast<size_t>(t.elements() * DTypeSize(t.dtype));
    if (bytes) std::memcpy(dst, p, bytes);
    dst += bytes;
  }
  return out;
}

void WriteSafetensors(const Safetensors& st, const std::string& path) {
  const std::vector<uint8_t> bytes = SerializeSafetensors(st);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw LoadError(tmp + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw LoadError(path + ": rename failed");
}

StTensor MakeF32(std::vector<int64_t> shape, std::vector<float> values) {
  StTensor t;
  t.dtype = StDType::kF32;
  t.shape = std::move(shape);
  t.f32 = std::move(values);
  return t;
}

}  // namespace sqhoi::codegen

// Safetensors reader and writer (checkpoints and golden fixtures). The reader
// is strict: header length vs file size, JSON syntax, duplicate names, entry
// fields, dtype F32/F16/U8/I32, shape x dtype size == byte range, offsets in
// bounds, non-overlapping and covering the buffer, finite F32 values. F16 tensors
// (half-size checkpoints) load as F32, exactly; the writer writes F32.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace sqhoi::codegen {

enum class StDType : uint8_t { kF32, kU8, kI32 };
const char* StDTypeName(StDType t);

struct StTensor {
  StDType dtype = StDType::kF32;
  std::vector<int64_t> shape;
  std::vector<float> f32;  // exactly one of these holds the data, by dtype
  std::vector<uint8_t> u8;
  std::vector<int32_t> i32;
  int64_t elements() const;
};

struct Safetensors {
  std::string source;  // file name for error messages
  std::map<std::string, StTensor> tensors;
  std::map<std::string, std::string> metadata;

  // Throws LoadError naming the file and the tensor when missing or of another dtype.
  const StTensor& at(const std::string& name) const;
  const std::vector<float>& f32(const std::string& name) const;
  bool has(const std::string& name) const { return tensors.count(name) != 0; }
};

Safetensors ParseSafetensors(const std::vector<uint8_t>& file, const std::string& source);
Safetensors LoadSafetensors(const std::string& path);

// Tensors in name order, packed without gaps; header padded to 8 bytes.
std::vector<uint8_t> SerializeSafetensors(const Safetensors& st);
// Writes to path + ".tmp" then renames, so no partial file is left behind.
void WriteSafetensors(const Safetensors& st, const std::string& path);

StTensor MakeF32(std::vector<int64_t> shape, std::vector<float> values);

}  // namespace sqhoi::codegen

// Writing a model package: atomic file writes, the one read-only weights blob
// (emitted as a raw .bin plus an assembler .incbin stub so even a 40M-parameter
// model compiles in seconds) and the NUL-separated name table.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace sqhoi::codegen {

// Writes `contents` to `path` via a temporary file in the same directory and a
// rename, so a reader never sees a partial file. Throws std::runtime_error
// naming the path on failure.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view contents);

// The read-only blob: every entry starts on a 64-byte boundary; padding is zero.
class BlobBuilder {
 public:
  // Appends `bytes` bytes and returns the entry's offset.
  int64_t Append(const void* data, int64_t bytes);
  template <typename T>
  int64_t AppendVector(const std::vector<T>& v) {
    return Append(v.data(), static_cast<int64_t>(v.size() * sizeof(T)));
  }
  const std::vector<uint8_t>& bytes() const { return bytes_; }
  int64_t size() const { return static_cast<int64_t>(bytes_.size()); }

 private:
  std::vector<uint8_t> bytes_;
};

// GNU assembler source defining `symbol` as a 64-byte-aligned read-only
// object with the contents of `bin_file_name` (found through the assembler's
// include path, so the text does not depend on the output directory).
// Valid for x86-64, AArch64 and Arm (uses %object, not @object).
std::string IncbinAssembly(const std::string& symbol, const std::string& bin_file_name, int64_t bytes);

// NUL-separated names; offset 0 is the empty string; equal names share storage.
class NameTable {
 public:
  NameTable() : data_(1, '\0') {}
  int32_t Add(const std::string& name);
  const std::string& data() const { return data_; }

 private:
  std::string data_;
  std::map<std::string, int32_t> offsets_;
};

// `s` as a C++ string literal (escapes quotes, backslashes, control bytes and
// NUL as octal), for emitting the name table.
std::string CppStringLiteral(std::string_view s);

}  // namespace sqhoi::codegen

#include "codegen/io/input_file.hpp"

#include <filesystem>
#include <fstream>

#include "codegen/io/load_error.hpp"

namespace sqhoi::codegen {

uint64_t CheckInputFile(const std::string& path, int64_t max_bytes) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw LoadError(path + ": cannot open (no such file)");
  if (std::filesystem::is_directory(status)) throw LoadError(path + ": is a directory, not a file");
  if (!std::filesystem::is_regular_file(status)) throw LoadError(path + ": is not a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw LoadError(path + ": cannot read its size: " + ec.message());
  if (size > static_cast<uint64_t>(max_bytes))
    throw LoadError(path + ": is " + std::to_string(size) + " bytes, above the limit of " + std::to_string(max_bytes));
  return size;
}

std::string ReadInputFile(const std::string& path, int64_t max_bytes) {
  const uint64_t size = CheckInputFile(path, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LoadError(path + ": cannot open");
  std::string bytes(static_cast<size_t>(size), '\0');
  if (size > 0 && !in.read(bytes.data(), static_cast<std::streamsize>(size))) throw LoadError(path + ": read failed");
  return bytes;
}

nlohmann::json ParseJson(const std::string& text, const std::string& source, int max_depth) {
  using nlohmann::json;
  // The callback sees each value's depth before the parser descends, so the
  // parse stops at the first level too deep.
  const auto limit_depth = [&](int depth, json::parse_event_t, json&) {
    if (depth >= max_depth)
      throw LoadError(source + ": JSON nested deeper than " + std::to_string(max_depth) + " levels");
    return true;
  };
  try {
    return json::parse(text, limit_depth);
  } catch (const json::exception& e) {  // syntax, invalid UTF-8, number overflow
    // The parser quotes the offending token whole (a 300-digit number): cut it short.
    std::string what = e.what();
    if (what.size() > 160) what = what.substr(0, 160) + "...";
    throw LoadError(source + ": invalid JSON: " + what);
  }
}

std::string JsonPreview(const nlohmann::json& value, size_t max_chars) {
  std::string text = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (text.size() > max_chars) text = text.substr(0, max_chars) + "...";
  return text;
}

}  // namespace sqhoi::codegen

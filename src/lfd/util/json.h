#pragma once
// Reading JSON input with errors a user can act on: every failure names the file, the path of
// the field inside it (e.g. `modules.generate.count`, `modules.list[3].centre_mm`) and what
// was expected. Comments (// and /* */) are allowed, so shipped presets can explain their
// choices. Unknown fields are errors (a typo must not silently fall back to a default).

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace lfd {

class JsonValue {
 public:
  // Parses text; `source` names it in errors (a file name, or e.g. "preset lfd72"). The text
  // must be one JSON value and nothing after it but white space and comments: trailing bytes of
  // any kind, a NUL byte among them, are an error.
  static JsonValue Parse(std::string_view text, std::string source);
  // Reads the file (a regular file of at most kJsonFileBound bytes, file_io.h) and parses it.
  static JsonValue Load(const std::filesystem::path& file);

  const std::string& source() const { return doc_->source; }
  // "" for the root, else e.g. "modules.list[3].centre_mm".
  const std::string& path() const { return path_; }
  const nlohmann::json& raw() const { return *value_; }

  bool IsObject() const { return value_->is_object(); }
  bool IsArray() const { return value_->is_array(); }
  bool Has(std::string_view key) const;

  // Member access on an object. Get() fails with "missing field" when absent.
  JsonValue Get(std::string_view key) const;
  std::optional<JsonValue> Find(std::string_view key) const;
  // Fails naming the first key of this object that is not in `allowed`.
  void ExpectOnlyKeys(std::initializer_list<std::string_view> allowed) const;
  void ExpectOnlyKeys(const std::vector<std::string_view>& allowed) const;

  // Array access.
  size_t Size() const;  // fails unless an array
  JsonValue At(size_t index) const;
  std::vector<JsonValue> Elements() const;

  // Scalars. Numbers must be finite.
  double AsDouble() const;
  double AsPositive() const;     // > 0
  double AsNonNegative() const;  // ≥ 0
  int AsInt() const;             // an integer value that fits in int
  int AsPositiveInt() const;     // ≥ 1
  // [width, height] in pixels, both integers within 1…kMaxResolution (a bound, so that a
  // broken file cannot ask for images larger than any projector or camera).
  static constexpr int kMaxResolution = 16384;
  std::pair<int, int> AsResolution() const;
  bool AsBool() const;
  std::string AsString() const;
  // A fixed-length array of finite numbers.
  template <size_t N>
  std::array<double, N> AsDoubleArray() const {
    std::array<double, N> out{};
    RequireArraySize(N);
    for (size_t i = 0; i < N; ++i) out[i] = At(i).AsDouble();
    return out;
  }

  // Throws InputError "<source>: <path>: expected <expected>, got <what is there>".
  [[noreturn]] void Fail(std::string_view expected) const;
  // Throws InputError "<source>: <path>: <message>" (for rule violations, not type errors).
  [[noreturn]] void FailMessage(std::string_view message) const;

 private:
  struct Document {
    std::string source;
    nlohmann::json root;
  };
  JsonValue(std::shared_ptr<const Document> doc, const nlohmann::json* value, std::string path)
      : doc_(std::move(doc)), value_(value), path_(std::move(path)) {}
  void RequireArraySize(size_t n) const;
  std::string Describe() const;

  std::shared_ptr<const Document> doc_;
  const nlohmann::json* value_;
  std::string path_;
};

// Serialises with two-space indentation and a final newline, and writes atomically.
void WriteJsonFile(const std::filesystem::path& file, const nlohmann::json& json);

}  // namespace lfd

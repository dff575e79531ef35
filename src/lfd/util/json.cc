#include "lfd/util/json.h"

#include <cmath>
#include <limits>

#include "lfd/util/error.h"
#include "lfd/util/file_io.h"
#include "lfd/util/output_files.h"

namespace lfd {
namespace {

// Line and column (1-based) of a byte offset, for parse errors.
std::pair<int, int> LineColumn(std::string_view text, size_t offset) {
  int line = 1, column = 1;
  for (size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

// The last "key": before `offset`, so that a parse error inside a value (NaN, a stray token)
// can still name the field it belongs to.
std::string KeyBefore(std::string_view text, size_t offset) {
  offset = std::min(offset, text.size());
  for (size_t colon = text.rfind(':', offset); colon != std::string_view::npos && colon > 0;
       colon = text.rfind(':', colon - 1)) {
    size_t end = colon;
    while (end > 0 && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
    if (end == 0 || text[end - 1] != '"') continue;
    const size_t begin = text.rfind('"', end - 2);
    if (begin == std::string_view::npos) return "";
    return std::string(text.substr(begin + 1, end - begin - 2));
  }
  return "";
}

std::string Snippet(const nlohmann::json& value) {
  std::string s = value.dump();
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

}  // namespace

JsonValue JsonValue::Parse(std::string_view text, std::string source) {
  auto doc = std::make_shared<Document>();
  doc->source = std::move(source);
  // nlohmann's lexer takes a NUL byte for the end of the input, so `{…}\0garbage` would parse
  // as `{…}` and the rest be ignored. JSON text holds no raw NUL (inside strings it must be
  // escaped as \u0000), so any NUL is refused where it stands.
  if (const size_t nul = text.find('\0'); nul != std::string_view::npos) {
    const auto [line, column] = LineColumn(text, nul);
    ThrowInputError("{}:{}:{}: not valid JSON: a NUL byte (byte {} of {}); expected JSON text (UTF-8) holding "
                    "one value and nothing after it",
                    doc->source, line, column, nul, text.size());
  }
  try {
    doc->root = nlohmann::json::parse(text, /*cb=*/nullptr, /*allow_exceptions=*/true,
                                      /*ignore_comments=*/true);
  } catch (const nlohmann::json::parse_error& e) {
    const size_t offset = e.byte > 0 ? e.byte - 1 : 0;
    const auto [line, column] = LineColumn(text, offset);
    const std::string key = KeyBefore(text, offset);
    // nlohmann's message starts with "[json.exception.parse_error.101] parse error at ...".
    std::string what = e.what();
    const size_t colon = what.find("syntax error");
    if (colon != std::string::npos) what = what.substr(colon);
    ThrowInputError("{}:{}:{}: not valid JSON{}: {} (numbers must be finite: NaN and Infinity "
                    "are not JSON)",
                    doc->source, line, column, key.empty() ? "" : fmt::format(" in field \"{}\"", key),
                    what);
  } catch (const nlohmann::json::exception& e) {
    // e.g. out_of_range.406: a number too large for a double.
    std::string what = e.what();
    const size_t bracket = what.find("] ");
    if (bracket != std::string::npos) what = what.substr(bracket + 2);
    ThrowInputError("{}: not valid JSON: {} (numbers must be finite)", doc->source, what);
  }
  const nlohmann::json* root = &doc->root;
  return JsonValue(std::move(doc), root, "");
}

JsonValue JsonValue::Load(const std::filesystem::path& file) {
  return Parse(ReadTextFile(file, kJsonFileBound), file.string());
}

bool JsonValue::Has(std::string_view key) const {
  return value_->is_object() && value_->contains(key);
}

JsonValue JsonValue::Get(std::string_view key) const {
  if (!value_->is_object()) Fail("an object");
  auto it = value_->find(key);
  if (it == value_->end()) {
    const std::string field = path_.empty() ? std::string(key) : path_ + "." + std::string(key);
    ThrowInputError("{}: {}: missing field", doc_->source, field);
  }
  return JsonValue(doc_, &*it, path_.empty() ? std::string(key) : path_ + "." + std::string(key));
}

std::optional<JsonValue> JsonValue::Find(std::string_view key) const {
  if (!value_->is_object()) Fail("an object");
  if (!value_->contains(key)) return std::nullopt;
  return Get(key);
}

void JsonValue::ExpectOnlyKeys(std::initializer_list<std::string_view> allowed) const {
  ExpectOnlyKeys(std::vector<std::string_view>(allowed));
}

void JsonValue::ExpectOnlyKeys(const std::vector<std::string_view>& allowed) const {
  if (!value_->is_object()) Fail("an object");
  for (auto it = value_->begin(); it != value_->end(); ++it) {
    bool known = false;
    for (std::string_view a : allowed) known = known || a == it.key();
    if (!known) {
      std::string list;
      for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      const std::string field = path_.empty() ? it.key() : path_ + "." + it.key();
      ThrowInputError("{}: {}: unknown field (expected one of: {})", doc_->source, field, list);
    }
  }
}

size_t JsonValue::Size() const {
  if (!value_->is_array()) Fail("an array");
  return value_->size();
}

JsonValue JsonValue::At(size_t index) const {
  if (!value_->is_array()) Fail("an array");
  if (index >= value_->size()) Fail(fmt::format("an array of at least {} elements", index + 1));
  return JsonValue(doc_, &(*value_)[index], fmt::format("{}[{}]", path_, index));
}

std::vector<JsonValue> JsonValue::Elements() const {
  std::vector<JsonValue> out;
  const size_t n = Size();
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) out.push_back(At(i));
  return out;
}

void JsonValue::RequireArraySize(size_t n) const {
  if (!value_->is_array() || value_->size() != n) {
    Fail(fmt::format("an array of {} numbers", n));
  }
}

double JsonValue::AsDouble() const {
  if (!value_->is_number()) Fail("a number");
  const double v = value_->get<double>();
  if (!std::isfinite(v)) Fail("a finite number");
  return v;
}

double JsonValue::AsPositive() const {
  const double v = AsDouble();
  if (!(v > 0.0)) Fail("a positive number");
  return v;
}

double JsonValue::AsNonNegative() const {
  const double v = AsDouble();
  if (!(v >= 0.0)) Fail("a number ≥ 0");
  return v;
}

int JsonValue::AsInt() const {
  if (!value_->is_number()) Fail("an integer");
  const double v = value_->get<double>();
  if (!std::isfinite(v) || v != std::floor(v) || v < std::numeric_limits<int>::min() ||
      v > std::numeric_limits<int>::max()) {
    Fail("an integer");
  }
  return static_cast<int>(v);
}

int JsonValue::AsPositiveInt() const {
  const int v = AsInt();
  if (v < 1) Fail("a positive integer");
  return v;
}

std::pair<int, int> JsonValue::AsResolution() const {
  if (!IsArray() || Size() != 2) Fail("[width, height] in pixels");
  for (size_t i = 0; i < 2; ++i) {
    if (At(i).AsPositiveInt() > kMaxResolution) At(i).Fail(fmt::format("1…{} pixels", kMaxResolution));
  }
  return {At(0).AsPositiveInt(), At(1).AsPositiveInt()};
}

bool JsonValue::AsBool() const {
  if (!value_->is_boolean()) Fail("true or false");
  return value_->get<bool>();
}

std::string JsonValue::AsString() const {
  if (!value_->is_string()) Fail("a string");
  return value_->get<std::string>();
}

std::string JsonValue::Describe() const {
  switch (value_->type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::object: return "an object";
    case nlohmann::json::value_t::array: return fmt::format("an array of {}", value_->size());
    case nlohmann::json::value_t::string: return fmt::format("the string {}", Snippet(*value_));
    case nlohmann::json::value_t::boolean: return value_->get<bool>() ? "true" : "false";
    default: return Snippet(*value_);
  }
}

void JsonValue::Fail(std::string_view expected) const {
  ThrowInputError("{}: {}: expected {}, got {}", doc_->source, path_.empty() ? "(top level)" : path_,
                  expected, Describe());
}

void JsonValue::FailMessage(std::string_view message) const {
  ThrowInputError("{}: {}: {}", doc_->source, path_.empty() ? "(top level)" : path_, message);
}

void WriteJsonFile(const std::filesystem::path& file, const nlohmann::json& json) {
  WriteFileAtomic(file, json.dump(2) + "\n");
}

}  // namespace lfd

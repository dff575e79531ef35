#include "lfd/serve/request_parameters.h"

#include <algorithm>

#include <fmt/format.h>

#include "lfd/serve/api_error.h"

namespace lfd {

bool DecodeUrlComponent(std::string_view text, std::string* decoded) {
  const auto hex = [](char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  decoded->clear();
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '+') {
      *decoded += ' ';
    } else if (text[i] != '%') {
      *decoded += text[i];
    } else {
      if (i + 2 >= text.size()) return false;
      const int high = hex(text[i + 1]), low = hex(text[i + 2]);
      if (high < 0 || low < 0) return false;
      *decoded += static_cast<char>(high * 16 + low);
      i += 2;
    }
  }
  return true;
}

void ParseRequestParameters(std::string_view text, const std::vector<std::string>& allowed, std::string_view where,
                            std::map<std::string, std::string>* params) {
  for (size_t begin = 0; begin <= text.size();) {
    const size_t end = std::min(text.find('&', begin), text.size());
    const std::string_view pair = text.substr(begin, end - begin);
    begin = end + 1;
    if (pair.empty()) continue;
    const size_t equals = pair.find('=');
    std::string name, value;
    if (!DecodeUrlComponent(pair.substr(0, equals), &name)) {
      throw ApiError{400, "", fmt::format("parameter \"{:.40}\": a '%' not followed by two hex digits", std::string(pair))};
    }
    if (equals != std::string_view::npos && !DecodeUrlComponent(pair.substr(equals + 1), &value)) {
      throw ApiError{400, name, fmt::format("{}: a '%' not followed by two hex digits in \"{:.40}\"", name, std::string(pair.substr(equals + 1)))};
    }
    if (name.empty()) throw ApiError{400, "", fmt::format("a parameter without a name (\"{:.40}\")", std::string(pair))};
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      std::string expected;
      for (const std::string& a : allowed) expected += (expected.empty() ? "" : ", ") + a;
      throw ApiError{400, name, allowed.empty() ? fmt::format("unknown parameter \"{:.40}\": {:.80} takes none", name, std::string(where))
                                                : fmt::format("unknown parameter \"{:.40}\": expected {}", name, expected)};
    }
    if (!params->emplace(name, value).second) {
      throw ApiError{400, name, fmt::format("parameter \"{:.40}\" given twice: expected it once", name)};
    }
  }
}

}  // namespace lfd

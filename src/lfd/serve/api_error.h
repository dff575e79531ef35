#pragma once
// What `lfd serve` answers a request it cannot take: HTTP `status` with the JSON
// {"error": message, "parameter": parameter} (docs/api.md).

#include <string>

namespace lfd {

struct ApiError {
  int status = 400;
  std::string parameter, message;
};

}  // namespace lfd

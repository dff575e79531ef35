#include "lfd/util/check.h"

#include <cstdio>
#include <cstdlib>

namespace lfd::internal {

void CheckFailed(const char* expression, const char* file, int line, const std::string& message) {
  std::fprintf(stderr, "%s:%d: internal check failed: %s%s%s\n", file, line, expression,
               message.empty() ? "" : ": ", message.c_str());
  std::fprintf(stderr, "This is a bug in lfd; please report it with the command that caused it.\n");
  std::fflush(stderr);
  std::abort();
}

}  // namespace lfd::internal

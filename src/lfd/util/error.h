#pragma once
// Errors at the edges of the engine (after Embree's error codes at API edges): bad input from a
// user or a file is an InputError whose message names the file, the field and what was
// expected; broken internal invariants are CHECK failures (check.h).

#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace lfd {

// Bad input: a malformed file, a bad option, a missing image. The CLI turns it into exit
// code 1, servers into an error reply; the message is meant for the user.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

template <typename... Args>
[[noreturn]] void ThrowInputError(fmt::format_string<Args...> format, Args&&... args) {
  throw InputError(fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace lfd

// LFD_REQUIRE(cond, "format", args...): throws lfd::InputError with the message when cond is
// false. For conditions on user input; the message must say what was expected.
#define LFD_REQUIRE(cond, ...)                  \
  do {                                          \
    if (!(cond)) ::lfd::ThrowInputError(__VA_ARGS__); \
  } while (false)

#pragma once
// Internal invariants (after pbrt-v4's CHECK): a failed check is a bug in lfd, never bad user
// input (use LFD_REQUIRE from error.h for that). Checks stay on in release builds. The message
// names the expression, the file and line and, where given, the values needed to replay it.

#include <string>

#include <fmt/format.h>

namespace lfd::internal {
[[noreturn]] void CheckFailed(const char* expression, const char* file, int line,
                              const std::string& message);
inline std::string CheckMessage() { return ""; }
template <typename... Args>
std::string CheckMessage(fmt::format_string<Args...> format, Args&&... args) {
  return fmt::format(format, std::forward<Args>(args)...);
}
}  // namespace lfd::internal

#define LFD_CHECK(cond, ...)                                                               \
  do {                                                                                     \
    if (!(cond)) [[unlikely]]                                                              \
      ::lfd::internal::CheckFailed(#cond, __FILE__, __LINE__,                              \
                                   ::lfd::internal::CheckMessage(__VA_ARGS__));         \
  } while (false)

#define LFD_CHECK_OP_(a, op, b, ...)                                                       \
  do {                                                                                     \
    const auto& lfd_check_a_ = (a);                                                        \
    const auto& lfd_check_b_ = (b);                                                        \
    if (!(lfd_check_a_ op lfd_check_b_)) [[unlikely]]                                      \
      ::lfd::internal::CheckFailed(                                                        \
          #a " " #op " " #b, __FILE__, __LINE__,                                           \
          ::fmt::format("{} vs {}. ", lfd_check_a_, lfd_check_b_) +                        \
              ::lfd::internal::CheckMessage(__VA_ARGS__));                               \
  } while (false)

#define LFD_CHECK_EQ(a, b, ...) LFD_CHECK_OP_(a, ==, b __VA_OPT__(, ) __VA_ARGS__)
#define LFD_CHECK_NE(a, b, ...) LFD_CHECK_OP_(a, !=, b __VA_OPT__(, ) __VA_ARGS__)
#define LFD_CHECK_LT(a, b, ...) LFD_CHECK_OP_(a, <, b __VA_OPT__(, ) __VA_ARGS__)
#define LFD_CHECK_LE(a, b, ...) LFD_CHECK_OP_(a, <=, b __VA_OPT__(, ) __VA_ARGS__)
#define LFD_CHECK_GT(a, b, ...) LFD_CHECK_OP_(a, >, b __VA_OPT__(, ) __VA_ARGS__)
#define LFD_CHECK_GE(a, b, ...) LFD_CHECK_OP_(a, >=, b __VA_OPT__(, ) __VA_ARGS__)

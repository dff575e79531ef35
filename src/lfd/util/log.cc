#include "lfd/util/log.h"

#include <spdlog/sinks/stdout_color_sinks.h>

namespace lfd {

void InitLogging(Verbosity verbosity) {
  auto logger = spdlog::get("lfd");
  if (!logger) {
    logger = spdlog::stderr_color_mt("lfd");
    logger->set_pattern("%^[%l]%$ %v");
    spdlog::set_default_logger(logger);
  }
  switch (verbosity) {
    case Verbosity::kQuiet: spdlog::set_level(spdlog::level::warn); break;
    case Verbosity::kNormal: spdlog::set_level(spdlog::level::info); break;
    case Verbosity::kVerbose: spdlog::set_level(spdlog::level::debug); break;
  }
}

}  // namespace lfd

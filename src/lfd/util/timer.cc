#include "lfd/util/timer.h"

#include "lfd/util/log.h"

namespace lfd {

ScopedTimer::~ScopedTimer() { spdlog::debug("{}: {:.3f} s", label_, timer_.ElapsedSeconds()); }

}  // namespace lfd

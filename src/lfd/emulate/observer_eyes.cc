#include "lfd/emulate/observer_eyes.h"

#include <cmath>

#include "lfd/display/display_geometry.h"
#include "lfd/util/error.h"

namespace lfd {

std::vector<Eigen::Vector3d> ObserverLineEyes(const Display& d, int count) {
  LFD_REQUIRE(count >= 1, "eyes: expected at least one, got {}", count);
  const double tan_half = std::tan(0.5 * d.fov_deg() * M_PI / 180.0);
  double half = d.observer().z() * tan_half - 0.5 * d.screen_width_mm();
  if (half <= 0) half = 0.5 * d.observer().z() * tan_half;
  std::vector<Eigen::Vector3d> eyes;
  for (int i = 0; i < count; ++i) {
    const double t = count == 1 ? 0.5 : static_cast<double>(i) / (count - 1);
    eyes.emplace_back(d.observer().x() - half + 2 * half * t, d.observer().y(), d.observer().z());
    // A display's observer and field of view can put the line's ends out of any eye's range.
    try {
      CheckEyePosition(eyes.back());
    } catch (const InputError& e) {
      ThrowInputError("display \"{}\": eye {} of {} along the observer line: {}", d.name(), i, count, e.what());
    }
  }
  return eyes;
}

}  // namespace lfd

#pragma once
// Where the emulator's eyes stand for sweeps and quality figures: along the observer line.

#include <vector>

#include <Eigen/Core>

#include "lfd/display/display.h"

namespace lfd {

// `count` eye positions evenly along the observer line over the zone that sees the whole
// screen lit (|x| ≤ D·tan(FOV/2) − W/2); for displays too narrow for one, over half the
// field of view. One eye: the central observer. Throws InputError, naming the display, when
// an eye falls outside CheckEyePosition's range (display_geometry.h).
std::vector<Eigen::Vector3d> ObserverLineEyes(const Display& display, int count);

}  // namespace lfd

#pragma once
// Similarity transforms in the JSON that lfd writes (capture.json and render.json
// "display_from_world"): {"scale": s, "rotation_wxyz": [w, x, y, z], "translation": [x, y, z]}.

#include <nlohmann/json.hpp>

#include "lfd/geometry/rigid3.h"
#include "lfd/util/json.h"

namespace lfd {

nlohmann::json Sim3ToJson(const Sim3d& transform);

// InputError naming the field when a number is missing or not finite, the scale is not
// positive, or the rotation quaternion is (near) zero; a quaternion that is not of unit length
// is normalised with a warning, as hand-edited files round their digits.
Sim3d Sim3FromJson(const JsonValue& json);

}  // namespace lfd

#pragma once
// Test helpers for the cluster's node and stream tests (not part of the library): a display
// and rig small enough to convert in milliseconds (tests/cli_fixture.h's tiny ones), the rig
// on the observer line — its 1 m scene distance scaled to the 400 mm observer distance — and
// camera images of smooth noise.

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/display/display_json.h"
#include "lfd/util/json.h"

namespace lfd::testing {

struct TinyNode {
  JsonValue display_json = JsonValue::Parse(
      R"({"name": "tiny", "screen": {"width_mm": 160, "height_mm": 90},
          "modules": {"generate": {"count": 8, "resolution": [64, 36], "fov_deg": 40, "angular_resolution_deg": 2}},
          "observer": {"distance_mm": 400}, "nodes": {"modules_per_node": 2}})",
      "tiny.json");
  Display display = DisplayFromJson(display_json);
  Rig rig = RigFromJson(JsonValue::Parse(R"({"name": "tiny", "generate": {"layout": "linear", "count": 3,
      "baseline": 0.3, "distance": 1.0, "resolution": [64, 48], "fov_deg": 50}})", "rig.json"));
  Sim3d display_from_world{400.0, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero()};
};

// One frame's camera images, different per frame: blurred uniform noise (seeded by the frame).
inline std::vector<cv::Mat> RandomCameras(const Rig& rig, uint64_t frame) {
  cv::RNG rng(frame + 1);
  std::vector<cv::Mat> out;
  for (const Camera& c : rig.cameras) {
    cv::Mat im(c.height, c.width, CV_8UC3);
    rng.fill(im, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(im, im, {3, 3}, 1.0);
    out.push_back(im);
  }
  return out;
}

}  // namespace lfd::testing

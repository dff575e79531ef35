#pragma once
// Raw 3D frames (thesis 3.6): only the camera pixels the display reads are sent. Each used
// camera is cropped to its used region — its bounding box, or (mask mode) the box with each
// unread pixel replaced by the nearest read one of its row, so nothing but read pixels is
// sent and the coder sees no edges — transposed (HPO regions are tall strips; transposed they are wide
// bands) and stacked into one image — in side-by-side columns of at most kMaxPackedHeight
// rows, as video coders limit frame sizes — with a layout descriptor to unpack it on the
// receiving side.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "lfd/transmit/usage_masks.h"
#include "lfd/util/json.h"

namespace lfd {

enum class PackMode { kBoundingBox, kMask };

constexpr int kMaxPackedHeight = 4096;

struct PackLayout {
  struct Region {
    int camera = 0;
    cv::Rect box;    // in the camera image
    int packed_x = 0, packed_y = 0;  // top-left of the transposed box in the packed image
    // The transposed box in the packed image.
    cv::Rect packed_rect() const { return {packed_x, packed_y, box.height, box.width}; }
  };
  PackMode mode = PackMode::kMask;
  int width = 0, height = 0;      // packed image size
  std::vector<cv::Size> cameras;  // every camera's size, for unpacking
  std::vector<Region> regions;    // used cameras only
  // The cameras' names, one per camera, when known (they name the unpacked files); else
  // empty and the files are cam000, cam001, ….
  std::vector<std::string> camera_names;

  nlohmann::json ToJson() const;
  // layout.json: InputError naming the file and field on unknown keys, a mode other than
  // "mask" or "bbox", sizes that are not positive (or above 16384), regions outside their
  // camera or the packed frame, a second region of one camera, and camera names that cannot
  // name files or repeat.
  static PackLayout FromJson(const JsonValue& json);
};

PackLayout MakePackLayout(const UsageMasks& masks, PackMode mode);
// cameras: one CV_8UC3 image per camera. Throws InputError when they do not match the layout.
cv::Mat PackFrame(const PackLayout& layout, const UsageMasks& masks, const std::vector<cv::Mat>& cameras);
// Full-size camera images, zero outside the sent regions.
std::vector<cv::Mat> UnpackFrame(const PackLayout& layout, const cv::Mat& packed);

}  // namespace lfd

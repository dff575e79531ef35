#pragma once
// Conversion tables (thesis 2.7.2–2.7.3, "simple light field rendering"): for every module
// pixel, the two cameras nearest to its rendering ray on either side, where the ray's screen
// point (taken as the scene point) lands in each, and the blend weights. The display and
// camera geometry are static, so the table is computed once; converting a frame is then a
// pure gather (plain_converter.h).

#include <array>
#include <cstdint>
#include <filesystem>
#include <istream>
#include <vector>

#include "lfd/capture/rig.h"
#include "lfd/display/display.h"
#include "lfd/geometry/rigid3.h"

namespace lfd {

// One module pixel's recipe: 12 bytes.
struct ConversionEntry {
  static constexpr uint8_t kNoCamera = 255;
  static constexpr int kSubpixel = 16;  // positions in 1/16 px (cameras up to 4095 px wide)
  uint16_t u[2] = {0, 0}, v[2] = {0, 0};  // sample positions (lfd convention, pixel centres at +½)
  uint8_t camera[2] = {kNoCamera, kNoCamera};
  uint16_t weight0 = 0;  // camera[0]'s weight × 65535; camera[1] gets the rest

  bool empty() const { return camera[0] == kNoCamera; }
};
static_assert(sizeof(ConversionEntry) == 12, "conversion entries must stay compact");

// Whether an entry's cameras exist and its bilinear footprints lie inside their images
// (sizes: width, height per camera): true for every entry lfd computes, checked for every
// entry of a table read from a file, so a gather never reads outside a camera image.
bool EntryFitsCameras(const ConversionEntry& e, const std::vector<std::pair<int, int>>& sizes);

// The geometry a table is made for: the display, the rig (cameras in world coordinates) and
// the display_from_world placement of the captured scene.
struct ConversionGeometry {
  const Display* display = nullptr;
  const Rig* rig = nullptr;
  Sim3d display_from_world;

  uint64_t DisplayFingerprint() const;
  uint64_t RigFingerprint() const;  // cameras and placement
};

// Computes the entry of one module pixel (centre at pixel + ½). The table and the on-the-fly
// converter both use this, so they give identical images.
class EntryComputer {
 public:
  explicit EntryComputer(const ConversionGeometry& geometry);
  ConversionEntry Compute(int module, const Eigen::Vector2d& pixel) const;
  const ConversionGeometry& geometry() const { return g_; }

 private:
  struct CameraInDisplay {
    int index;
    Eigen::Vector3d centre;  // display frame
  };
  ConversionGeometry g_;
  Sim3d world_from_display_;
  std::vector<CameraInDisplay> by_angle_;  // sorted by direction seen from the screen centre
  bool Sample(int camera, const Eigen::Vector3d& point_in_world, uint16_t* u, uint16_t* v) const;
};

class ConversionTable {
 public:
  // Builds the entries of modules [first, last) in parallel.
  static ConversionTable Build(const ConversionGeometry& geometry, int first, int last);
  // Reads a table written by Save, refusing (InputError naming the file) one that is
  // truncated, corrupt, of another version, or made for another display, rig or placement.
  static ConversionTable Load(const std::filesystem::path& file, const ConversionGeometry& geometry);
  // The same from a stream (`file` names it in errors).
  static ConversionTable Load(std::istream& in, const std::filesystem::path& file, const ConversionGeometry& geometry);
  void Save(const std::filesystem::path& file) const;

  int first_module() const { return first_; }
  int last_module() const { return last_; }
  const std::vector<ConversionEntry>& entries(int module) const;
  int width(int module) const { return sizes_.at(static_cast<size_t>(module - first_)).first; }
  int height(int module) const { return sizes_.at(static_cast<size_t>(module - first_)).second; }
  size_t bytes() const;
  int camera_count() const { return static_cast<int>(camera_sizes_.size()); }
  // The cameras' image sizes (width, height) the entries sample, in rig order.
  const std::vector<std::pair<int, int>>& camera_sizes() const { return camera_sizes_; }

 private:
  int first_ = 0, last_ = 0;
  std::vector<std::pair<int, int>> camera_sizes_;
  uint64_t display_fingerprint_ = 0, rig_fingerprint_ = 0;
  std::vector<std::pair<int, int>> sizes_;
  std::vector<std::vector<ConversionEntry>> entries_;
};

}  // namespace lfd

#pragma once
// A scene (thesis 2.6, 4.6.1): triangle meshes with base colours or textures, a deterministic
// shading model, a background, a region of interest that is to fit the display, and simple
// motion paths so captures can move over frames. World units are metres; y is up and viewers
// look from +z towards −z (as the display frame).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "lfd/geometry/region_of_interest.h"
#include "lfd/geometry/rigid3.h"

namespace lfd {

// An 8-bit RGB image sampled bilinearly with repeat wrapping (texture coordinates in [0, 1]
// cover it once; v = 0 is the top row, as glTF and OBJ-after-flip use).
struct Texture {
  std::string name;
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // row-major, 3 bytes a pixel

  Eigen::Vector3f Sample(float u, float v) const;  // colour in [0, 1]
};

// World-space motion over frames: offset(frame) = amplitude · sin(2π·frame/period + phase).
struct Motion {
  Eigen::Vector3d amplitude = Eigen::Vector3d::Zero();
  double period_frames = 50.0;
  double phase = 0.0;

  Eigen::Vector3d OffsetAt(int frame) const;
};

struct Mesh {
  std::string name;
  int object_id = 0;  // reported per ray; meshes of one model share it
  std::vector<Eigen::Vector3f> positions;  // object space
  std::vector<Eigen::Vector2f> uvs;        // empty, or one per position
  std::vector<Eigen::Vector3i> triangles;  // indices into positions
  Eigen::Vector3f colour = Eigen::Vector3f::Ones();  // base colour, multiplies the texture
  int texture = -1;                                   // index into Scene::textures, or −1
  // A white Blinn-Phong highlight, specular · max(0, n·h)^shininess added to the shaded colour
  // (h halfway between the light and the viewer): view-dependent, so every camera and every
  // display ray sees it elsewhere. 0: matte.
  float specular = 0.0f;
  float shininess = 40.0f;
  Eigen::Affine3d world_from_object = Eigen::Affine3d::Identity();
  Motion motion;
};

// Shading: colour = base · texture · (ambient + diffuse · max(0, n·l)) + the mesh's highlight,
// two-sided, no noise.
struct Lighting {
  Eigen::Vector3d direction_to_light = Eigen::Vector3d(0.3, 0.8, 0.5).normalized();
  double ambient = 0.35;
  double diffuse = 0.65;
};

struct Scene {
  std::string name;
  std::vector<Mesh> meshes;
  std::vector<Texture> textures;
  Lighting lighting;
  Eigen::Vector3f background = Eigen::Vector3f(0.55f, 0.65f, 0.8f);
  RegionOfInterest roi;
  // Where a camera rig stands by default (the centroid of its camera centres is put here).
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  // Display placement: the ROI centre goes this fraction of the back comfortable depth
  // behind the screen (thesis 2.6: "slightly behind the screen").
  double behind_screen_fraction = 0.0;
  // Display placement: the scene is tilted about the display x axis by this angle (positive:
  // the far side rises, as when looking down onto the scene), so a deep scene on a ground
  // shows its ground rather than a thin band at eye level.
  double placement_pitch_deg = 0.0;
  // An explicit display_from_world (world m → display mm) that replaces the automatic
  // placement when set (scene JSON "display_from_world").
  std::optional<Sim3d> display_from_world;

  size_t TriangleCount() const;
  // World-space bounds of all meshes at a frame.
  Eigen::AlignedBox3d Bounds(int frame = 0) const;
  // InputError naming `source` on meshes without triangles, bad indices, bad textures.
  void Check(const std::string& source) const;
};

}  // namespace lfd

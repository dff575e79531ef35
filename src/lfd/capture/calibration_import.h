#pragma once
// Importing camera calibration from other tools into a Rig (docs/formats.md, "Calibration
// import"):
//  - OpenCV FileStorage (YAML, XML or JSON): one camera per file, or a `cameras` sequence;
//  - COLMAP text models: cameras.txt + images.txt.
// Both convert to lfd's pixel convention (pixel centres at +0.5): OpenCV's principal point
// moves by +0.5 px; COLMAP already uses lfd's convention.

#include <filesystem>
#include <string>
#include <vector>

#include "lfd/capture/rig.h"

namespace lfd {

// Each file holds either one camera (image_width, image_height, camera_matrix,
// distortion_coefficients, and optionally R or rvec, and T or tvec) or a sequence `cameras`
// of such maps (each may add `name`). Cameras keep file order.
Rig ImportOpenCvCalibration(const std::vector<std::filesystem::path>& files, const std::string& name,
                            const std::string& unit = "m");

// Reads `folder`/cameras.txt and `folder`/images.txt (COLMAP's text export). Cameras are
// ordered by image name. Supported camera models: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL,
// RADIAL, OPENCV, FULL_OPENCV.
Rig ImportColmap(const std::filesystem::path& folder, const std::string& name,
                 const std::string& unit = "m");

// The same from the files' text (the names are for errors): what ImportColmap and the fuzz
// targets use.
Rig ImportColmapText(const std::string& cameras_text, const std::string& cameras_file, const std::string& images_text,
                     const std::string& images_file, const std::string& name, const std::string& unit = "m");

// The cameras of one OpenCV FileStorage text (`source` names it in errors): its `cameras`
// sequence (unnamed ones become cam<first_index + i>) or its one camera, named
// `single_camera_name` unless it has a name.
std::vector<Camera> CamerasFromOpenCvText(const std::string& text, const std::string& source,
                                          const std::string& single_camera_name, size_t first_index = 0);

}  // namespace lfd

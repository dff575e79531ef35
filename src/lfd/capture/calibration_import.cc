#include "lfd/capture/calibration_import.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "lfd/util/error.h"
#include "lfd/util/file_io.h"

namespace lfd {
namespace {

// Calibration matrices are small (3×3, 3×1, up to 8 coefficients).
constexpr int kMaxMatrixValues = 64;
// An OpenCV FileStorage file holds one or a list of cameras' matrices. (A COLMAP text model
// gets the general kInputFileBound: its images.txt lists every image's 2D points.)
constexpr FileSizeBound kCalibrationFileBound{uint64_t{64} << 20, "an OpenCV calibration file"};

cv::Mat ReadMat(const cv::FileNode& node, const std::string& what, int rows, int cols) {
  // OpenCV allocates rows × cols as the file declares them before it reads the data (a file
  // declaring 10^9 rows made it ask for 48 GB): check the declaration first.
  if (!node.isMap()) ThrowInputError("{}: expected an opencv-matrix (rows, cols, dt, data)", what);
  const cv::FileNode declared_rows = node["rows"], declared_cols = node["cols"], data = node["data"];
  if (!declared_rows.isInt() || !declared_cols.isInt() || !data.isSeq()) {
    ThrowInputError("{}: expected an opencv-matrix with integer rows and cols and a data sequence", what);
  }
  const int64_t r = static_cast<int>(declared_rows), c = static_cast<int>(declared_cols);
  if (r < 1 || c < 1 || r * c > kMaxMatrixValues || data.size() > static_cast<size_t>(4 * kMaxMatrixValues)) {
    ThrowInputError("{}: a {}×{} matrix of {} values; expected a calibration matrix of at most {} values", what, r, c,
                    data.size(), kMaxMatrixValues);
  }
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception&) {
    ThrowInputError("{}: expected a matrix", what);
  }
  if (m.empty()) ThrowInputError("{}: missing or empty matrix", what);
  if (m.total() != static_cast<size_t>(rows * cols) && !(rows == -1)) {
    ThrowInputError("{}: expected {}×{} values, got {}×{}", what, rows, cols, m.rows, m.cols);
  }
  m.convertTo(m, CV_64F);
  return rows > 0 ? m.reshape(1, rows) : m;
}

Camera CameraFromNode(const cv::FileNode& node, const std::string& what, const std::string& name) {
  Camera cam;
  cam.name = name;
  if (!node["name"].empty() && node["name"].isString()) cam.name = static_cast<std::string>(node["name"]);
  for (const char* key : {"image_width", "image_height", "camera_matrix"}) {
    if (node[key].empty()) ThrowInputError("{}: missing field {}", what, key);
  }
  if (!node["image_width"].isInt() || !node["image_height"].isInt()) {
    ThrowInputError("{}: image_width and image_height must be integers", what);
  }
  cam.width = static_cast<int>(node["image_width"]);
  cam.height = static_cast<int>(node["image_height"]);
  const cv::Mat k = ReadMat(node["camera_matrix"], what + ": camera_matrix", 3, 3);
  cv::cv2eigen(k, cam.K);
  cam.K(0, 2) += 0.5;  // OpenCV pixel centres are integers; lfd's are at +0.5
  cam.K(1, 2) += 0.5;
  if (!node["distortion_coefficients"].empty()) {
    const cv::Mat d = ReadMat(node["distortion_coefficients"], what + ": distortion_coefficients", -1, -1);
    const size_t n = d.total();
    if (n != 4 && n != 5 && n != 8) {
      ThrowInputError("{}: distortion_coefficients: expected 4, 5 or 8 values, got {}", what, n);
    }
    for (size_t i = 0; i < n; ++i) cam.distortion[i] = d.at<double>(static_cast<int>(i));
  }
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  if (!node["R"].empty()) {
    cv::cv2eigen(ReadMat(node["R"], what + ": R", 3, 3), r);
  } else if (!node["rvec"].empty()) {
    cv::Mat rm;
    cv::Rodrigues(ReadMat(node["rvec"], what + ": rvec", 3, 1), rm);
    cv::cv2eigen(rm, r);
  }
  if ((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0) {
    ThrowInputError("{}: R: expected a rotation matrix", what);
  }
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (const char* key : {"T", "tvec"}) {
    if (!node[key].empty()) {
      cv::Mat tm = ReadMat(node[key], what + ": " + key, 3, 1);
      t = Eigen::Vector3d(tm.at<double>(0), tm.at<double>(1), tm.at<double>(2));
      break;
    }
  }
  cam.camera_from_world = Rigid3d(Eigen::Quaterniond(r), t);
  cam.Check(what);
  return cam;
}

std::vector<std::string> Tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

double ParseNumber(const std::string& token, const std::string& where) {
  try {
    size_t used = 0;
    const double v = std::stod(token, &used);
    if (used != token.size() || !std::isfinite(v)) throw std::invalid_argument(token);
    return v;
  } catch (const std::exception&) {
    ThrowInputError("{}: expected a number, got \"{}\"", where, token);
  }
}

int ParseInt(const std::string& token, const std::string& where) {
  const double v = ParseNumber(token, where);
  if (v != std::floor(v) || v < -2147483648.0 || v > 2147483647.0) {
    ThrowInputError("{}: expected an integer, got \"{}\"", where, token);
  }
  return static_cast<int>(v);
}

// Lines that are neither empty nor comments, with their 1-based line numbers.
std::vector<std::pair<int, std::string>> DataLines(const std::string& text) {
  std::vector<std::pair<int, std::string>> out;
  std::istringstream in(text);
  int number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    out.emplace_back(number, line);
  }
  return out;
}

struct ColmapIntrinsics {
  int width = 0, height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::array<double, 8> distortion{};
};

ColmapIntrinsics ParseColmapCamera(const std::vector<std::string>& t, const std::string& where) {
  ColmapIntrinsics c;
  const std::string& model = t[1];
  c.width = ParseInt(t[2], where + " (WIDTH)");
  c.height = ParseInt(t[3], where + " (HEIGHT)");
  if (c.width <= 0 || c.height <= 0) ThrowInputError("{}: image size must be positive", where);
  std::vector<double> p;
  for (size_t i = 4; i < t.size(); ++i) p.push_back(ParseNumber(t[i], where + " (PARAMS)"));
  const std::map<std::string, size_t> counts = {{"SIMPLE_PINHOLE", 3}, {"PINHOLE", 4},
                                                {"SIMPLE_RADIAL", 4}, {"RADIAL", 5},
                                                {"OPENCV", 8}, {"FULL_OPENCV", 12}};
  const auto it = counts.find(model);
  if (it == counts.end()) {
    ThrowInputError("{}: camera model {} is not supported (expected SIMPLE_PINHOLE, PINHOLE, "
                    "SIMPLE_RADIAL, RADIAL, OPENCV or FULL_OPENCV)",
                    where, model);
  }
  if (p.size() != it->second) {
    ThrowInputError("{}: model {} takes {} parameters, got {}", where, model, it->second, p.size());
  }
  const bool single_focal = model == "SIMPLE_PINHOLE" || model == "SIMPLE_RADIAL" || model == "RADIAL";
  const double fx = p[0], fy = single_focal ? p[0] : p[1];
  const double cx = single_focal ? p[1] : p[2], cy = single_focal ? p[2] : p[3];
  c.K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  if (model == "SIMPLE_RADIAL") c.distortion[0] = p[3];
  if (model == "RADIAL") c.distortion[0] = p[3], c.distortion[1] = p[4];
  if (model == "OPENCV" || model == "FULL_OPENCV") {
    c.distortion[0] = p[4];  // k1
    c.distortion[1] = p[5];  // k2
    c.distortion[2] = p[6];  // p1
    c.distortion[3] = p[7];  // p2
  }
  if (model == "FULL_OPENCV") {
    for (size_t i = 0; i < 4; ++i) c.distortion[4 + i] = p[8 + i];  // k3 k4 k5 k6
  }
  return c;
}

}  // namespace

std::vector<Camera> CamerasFromOpenCvText(const std::string& text, const std::string& source,
                                          const std::string& single_camera_name, size_t first_index) {
  std::vector<Camera> result;
  // FileStorage files are text. OpenCV's parsers treat the buffer as a C string: a NUL byte
  // inside one made its XML parser read through a null pointer (found by fuzzing), so bytes no
  // YAML, XML or JSON text holds are refused first.
  for (size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f || c == 0xfe || c == 0xff) {
      ThrowInputError("{}: byte {} is 0x{:02x}; expected the text of an OpenCV FileStorage file (YAML, XML or JSON)",
                      source, i, c);
    }
  }
  // OpenCV's YAML reader loops forever on a document marker "---" that does not start its line
  // (found by fuzzing: `    0---` under a mapping); no calibration file has one.
  for (size_t at = text.find("---"); at != std::string::npos; at = text.find("---", at + 3)) {
    if (at > 0 && text[at - 1] != '\n' && text[at - 1] != '-') {
      ThrowInputError("{}: \"---\" at byte {} inside a line; YAML document markers must start their line", source, at);
    }
  }
  cv::FileStorage fs;
  try {
    // Open from memory so the format is detected from the content.
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  } catch (const cv::Exception& e) {
    ThrowInputError("{}: not a readable OpenCV FileStorage file (YAML, XML or JSON): {}", source, e.err);
  } catch (const std::exception& e) {
    // OpenCV's parsers also let standard exceptions through (a YAML file made its parser ask
    // for an impossible string: std::length_error, found by fuzzing).
    ThrowInputError("{}: not a readable OpenCV FileStorage file (YAML, XML or JSON): {}", source, e.what());
  }
  if (!fs.isOpened()) ThrowInputError("{}: not a readable OpenCV FileStorage file (YAML, XML or JSON)", source);
  // OpenCV throws from node access on structures it did not expect (a scalar where a map
  // should be); that is bad input, reported with the file.
  try {
    const cv::FileNode cameras = fs["cameras"];
    if (!cameras.empty()) {
      if (!cameras.isSeq()) ThrowInputError("{}: cameras: expected a sequence of cameras", source);
      int i = 0;
      for (const cv::FileNode& node : cameras) {
        if (!node.isMap()) ThrowInputError("{}: cameras[{}]: expected a map of camera fields", source, i);
        result.push_back(CameraFromNode(node, fmt::format("{}: cameras[{}]", source, i),
                                        fmt::format("cam{:03d}", first_index + result.size())));
        ++i;
      }
    } else {
      if (!fs.root().isMap()) ThrowInputError("{}: expected a map of camera fields at the top", source);
      result.push_back(CameraFromNode(fs.root(), source, single_camera_name));
    }
  } catch (const InputError&) {
    throw;
  } catch (const cv::Exception& e) {
    ThrowInputError("{}: OpenCV cannot read it as a calibration: {}", source, e.err);
  } catch (const std::exception& e) {
    ThrowInputError("{}: OpenCV cannot read it as a calibration: {}", source, e.what());
  }
  return result;
}

Rig ImportOpenCvCalibration(const std::vector<std::filesystem::path>& files, const std::string& name,
                            const std::string& unit) {
  LFD_REQUIRE(!files.empty(), "OpenCV calibration import: expected at least one file");
  Rig rig;
  rig.name = name;
  rig.unit = unit;
  for (const auto& file : files) {
    // ReadTextFile names a missing file clearly.
    for (Camera& c : CamerasFromOpenCvText(ReadTextFile(file, kCalibrationFileBound), file.string(), file.stem().string(), rig.cameras.size())) {
      rig.cameras.push_back(std::move(c));
    }
  }
  rig.Check(name);
  return rig;
}

Rig ImportColmap(const std::filesystem::path& folder, const std::string& name, const std::string& unit) {
  return ImportColmapText(ReadTextFile(folder / "cameras.txt", kInputFileBound), (folder / "cameras.txt").string(),
                          ReadTextFile(folder / "images.txt", kInputFileBound), (folder / "images.txt").string(),
                          name, unit);
}

Rig ImportColmapText(const std::string& cameras_text, const std::string& cameras_file, const std::string& images_text,
                     const std::string& images_file, const std::string& name, const std::string& unit) {
  std::map<int, ColmapIntrinsics> intrinsics;
  for (const auto& [number, line] : DataLines(cameras_text)) {
    const std::string where = fmt::format("{}:{}", cameras_file, number);
    const auto t = Tokens(line);
    if (t.size() < 5) {
      ThrowInputError("{}: expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS..., got \"{}\"", where, line);
    }
    const int id = ParseInt(t[0], where + " (CAMERA_ID)");
    if (intrinsics.count(id)) ThrowInputError("{}: camera id {} appears twice", where, id);
    intrinsics[id] = ParseColmapCamera(t, where);
  }
  LFD_REQUIRE(!intrinsics.empty(), "{}: no cameras", cameras_file);

  // images.txt: two lines per image; the second (2D points) may be empty, so read by lines.
  std::vector<std::pair<std::string, Camera>> images;
  std::istringstream in(images_text);
  int number = 0;
  bool expect_points = false;
  for (std::string line; std::getline(in, line);) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (expect_points) {  // POINTS2D line: not needed for the rig
      expect_points = false;
      continue;
    }
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string where = fmt::format("{}:{}", images_file, number);
    const auto t = Tokens(line);
    if (t.size() < 10) {
      ThrowInputError("{}: expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, got \"{}\"",
                      where, line);
    }
    double q[4], tr[3];
    for (int i = 0; i < 4; ++i) q[i] = ParseNumber(t[1 + i], where + " (quaternion)");
    for (int i = 0; i < 3; ++i) tr[i] = ParseNumber(t[5 + i], where + " (translation)");
    const int camera_id = ParseInt(t[8], where + " (CAMERA_ID)");
    const auto it = intrinsics.find(camera_id);
    if (it == intrinsics.end()) {
      ThrowInputError("{}: camera id {} is not in {}", where, camera_id, cameras_file);
    }
    const Eigen::Quaterniond rotation(q[0], q[1], q[2], q[3]);
    if (std::abs(rotation.norm() - 1.0) > 1e-3) {
      ThrowInputError("{}: quaternion must have unit length, got {}", where, rotation.norm());
    }
    Camera cam;
    cam.name = t[9];
    cam.width = it->second.width;
    cam.height = it->second.height;
    cam.K = it->second.K;
    cam.distortion = it->second.distortion;
    cam.camera_from_world = Rigid3d(rotation, Eigen::Vector3d(tr[0], tr[1], tr[2]));
    cam.Check(where);
    images.emplace_back(cam.name, cam);
    expect_points = true;
  }
  LFD_REQUIRE(!images.empty(), "{}: no images", images_file);
  std::stable_sort(images.begin(), images.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  Rig rig;
  rig.name = name;
  rig.unit = unit;
  for (auto& [image_name, cam] : images) rig.cameras.push_back(std::move(cam));
  rig.Check(name);
  return rig;
}

}  // namespace lfd

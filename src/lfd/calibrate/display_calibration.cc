#include "lfd/calibrate/display_calibration.h"

#include <algorithm>
#include <cmath>

#include <Eigen/QR>
#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "lfd/util/error.h"
#include "lfd/util/image_io.h"
#include "lfd/util/parallel.h"

namespace lfd {

void CalibrationOptions::Check() const {
  LFD_REQUIRE(std::isfinite(outlier_px) && outlier_px > 0, "calibrate: outlier_px {}; expected > 0", outlier_px);
  LFD_REQUIRE(min_corners >= 8, "calibrate: min_corners {}; expected ≥ 8 (a homography and a margin)", min_corners);
}

nlohmann::json PhotoManifest::ToJson() const {
  nlohmann::json photos_json = nlohmann::json::array();
  for (const CalibrationPhoto& p : photos) {
    nlohmann::json j = {{"module", p.module}, {"pattern", p.pattern}, {"file", p.file}};
    if (p.pattern == "checkerboard") {
      j["board"] = {{"square_px", p.board.square_px}, {"squares", {p.board.squares_x, p.board.squares_y}}, {"origin_px", {p.board.x0, p.board.y0}}};
    }
    photos_json.push_back(j);
  }
  return {{"format", "lfd-calibration-photos"}, {"version", 1}, {"design", design}, {"camera", camera}, {"photos", photos_json}};
}

PhotoManifest PhotoManifest::FromJson(const JsonValue& j) {
  j.ExpectOnlyKeys({"format", "version", "design", "camera", "photos"});
  LFD_REQUIRE(j.Get("format").AsString() == "lfd-calibration-photos", "{}: format: expected \"lfd-calibration-photos\"", j.source());
  LFD_REQUIRE(j.Get("version").AsInt() == 1, "{}: version {}: this lfd reads version 1", j.source(), j.Get("version").AsInt());
  PhotoManifest m;
  m.design = j.Get("design").AsString();
  m.camera = j.Get("camera").AsString();
  for (const JsonValue& p : j.Get("photos").Elements()) {
    p.ExpectOnlyKeys({"module", "pattern", "file", "board"});
    CalibrationPhoto photo;
    photo.module = p.Get("module").AsInt();
    photo.pattern = p.Get("pattern").AsString();
    photo.file = p.Get("file").AsString();
    if (photo.pattern != "checkerboard" && photo.pattern != "mirror") p.Get("pattern").Fail("\"checkerboard\" or \"mirror\"");
    if (photo.file.find('/') != std::string::npos || photo.file.rfind("..", 0) == 0) p.Get("file").Fail("a file name in the folder");
    if (photo.pattern == "checkerboard") {
      const JsonValue b = p.Get("board");
      b.ExpectOnlyKeys({"square_px", "squares", "origin_px"});
      photo.board.square_px = b.Get("square_px").AsPositiveInt();
      const auto squares = b.Get("squares").AsDoubleArray<2>();
      const auto origin = b.Get("origin_px").AsDoubleArray<2>();
      photo.board.squares_x = static_cast<int>(squares[0]);
      photo.board.squares_y = static_cast<int>(squares[1]);
      photo.board.x0 = static_cast<int>(origin[0]);
      photo.board.y0 = static_cast<int>(origin[1]);
      if (photo.board.squares_x < 3 || photo.board.squares_y < 3 || photo.board.squares_x > 200 || photo.board.squares_y > 200) {
        b.Get("squares").Fail("3…200 squares each way");
      }
    }
    m.photos.push_back(std::move(photo));
  }
  return m;
}

namespace {

std::array<double, 10> Monomials(const Eigen::Vector2d& ideal, int w, int h) {
  const double x = (ideal.x() - w / 2.0) / (w / 2.0), y = (ideal.y() - h / 2.0) / (h / 2.0);
  return {1, x, y, x * x, x * y, y * y, x * x * x, x * x * y, x * y * y, y * y * y};
}

Eigen::Vector2d ApplyH(const Eigen::Matrix3d& h, const Eigen::Vector2d& s) {
  const Eigen::Vector3d p = h * Eigen::Vector3d(s.x(), s.y(), 1.0);
  return p.head<2>() / p.z();
}

// The screen point (z = 0) a camera pixel sees; nullopt when its ray misses the plane.
std::optional<Eigen::Vector2d> ScreenPointOf(const Camera& camera, const Eigen::Vector2d& pixel) {
  const Ray r = camera.RayOfPixel(pixel);
  if (!(r.direction.z() < 0)) return std::nullopt;
  const double t = -r.origin.z() / r.direction.z();
  return Eigen::Vector2d(r.origin.x() + t * r.direction.x(), r.origin.y() + t * r.direction.y());
}

}  // namespace

ModuleCalibration FitModule(const Display& design, int module, const std::vector<Eigen::Vector2d>& screen,
                            const std::vector<Eigen::Vector2d>& pixels, const CalibrationOptions& o) {
  const ModuleProjection& d = design.module(module);
  const int w = d.width(), h = d.height();
  ModuleCalibration c;
  c.module = module;
  c.corners = static_cast<int>(screen.size());
  std::vector<bool> active(screen.size(), true);
  Eigen::Matrix3d homography = Eigen::Matrix3d::Identity();
  for (int round = 0; round < 4; ++round) {
    std::vector<cv::Point2d> src, dst;
    for (size_t k = 0; k < screen.size(); ++k) {
      if (!active[k]) continue;
      src.emplace_back(screen[k].x(), screen[k].y());
      dst.emplace_back(pixels[k].x(), pixels[k].y());
    }
    if (static_cast<int>(src.size()) < o.min_corners) {
      c.why = fmt::format("{} corners left of {}; expected at least {}", src.size(), screen.size(), o.min_corners);
      return c;
    }
    const cv::Mat hm = cv::findHomography(src, dst, 0);
    if (hm.empty()) {
      c.why = "the corners do not determine a homography";
      return c;
    }
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) homography(i, j) = hm.at<double>(i, j);
    }
    // The warp: what remains, as a cubic of the ideal position.
    c.warp = CubicWarp{};
    if (o.fit_warp) {
      Eigen::MatrixXd a(static_cast<Eigen::Index>(src.size()), 10);
      Eigen::VectorXd bu(a.rows()), bv(a.rows());
      Eigen::Index row = 0;
      for (size_t k = 0; k < screen.size(); ++k) {
        if (!active[k]) continue;
        const Eigen::Vector2d ideal = ApplyH(homography, screen[k]);
        const auto m = Monomials(ideal, w, h);
        for (int q = 0; q < 10; ++q) a(row, q) = m[static_cast<size_t>(q)];
        bu(row) = pixels[k].x() - ideal.x();
        bv(row) = pixels[k].y() - ideal.y();
        ++row;
      }
      const auto qr = a.colPivHouseholderQr();
      const Eigen::VectorXd du = qr.solve(bu), dv = qr.solve(bv);
      for (int q = 0; q < 10; ++q) {
        c.warp.du[static_cast<size_t>(q)] = du(q);
        c.warp.dv[static_cast<size_t>(q)] = dv(q);
      }
      if (c.warp.MinJacobianDeterminant(w, h) < 0.2) c.warp = CubicWarp{};  // it would fold over: the projection alone
    }
    double sum = 0, sum_projection = 0;
    int n = 0;
    std::vector<double> residual(screen.size());
    for (size_t k = 0; k < screen.size(); ++k) {
      const Eigen::Vector2d ideal = ApplyH(homography, screen[k]);
      residual[k] = (c.warp.Apply(ideal, w, h) - pixels[k]).norm();
      if (!active[k]) continue;
      sum += residual[k] * residual[k];
      sum_projection += (ideal - pixels[k]).squaredNorm();
      ++n;
    }
    c.rms_px = std::sqrt(sum / n);
    c.rms_projection_px = std::sqrt(sum_projection / n);
    const double threshold = std::max(o.outlier_px, 3 * c.rms_px);
    bool changed = false;
    for (size_t k = 0; k < screen.size(); ++k) {
      const bool keep = residual[k] <= threshold;
      changed = changed || keep != active[k];
      active[k] = keep;
    }
    if (!changed) break;
  }
  c.outliers = static_cast<int>(std::count(active.begin(), active.end(), false));
  // The 3×4 projection from the homography of the screen plane and the known centre:
  // P·(x, y, 0, 1) = H·(x, y, 1), P·(c, 1) = 0.
  const Eigen::Vector3d centre = d.centre();
  Eigen::Matrix<double, 3, 4> p;
  p.col(0) = homography.col(0);
  p.col(1) = homography.col(1);
  p.col(3) = homography.col(2);
  p.col(2) = -(homography.col(0) * centre.x() + homography.col(1) * centre.y() + homography.col(2)) / centre.z();
  p /= p.row(2).head<3>().norm();
  if (p(2, 3) < 0) p = -p;  // the screen in front of the module
  c.projection = p;
  try {
    ModuleProjection::FromMatrix(p, w, h, c.warp, fmt::format("module {}", module));
    c.calibrated = true;
  } catch (const InputError& e) {
    c.why = e.what();
  }
  return c;
}

std::vector<double> ScreenProfile(const cv::Mat& photo, const Camera& camera, const Display& design) {
  const double hw = design.screen_width_mm() / 2, hh = design.screen_height_mm() / 2, step = 2.0;
  std::vector<double> profile;
  for (double x = -hw + step / 2; x < hw; x += step) {
    std::vector<double> column;
    for (int r = -3; r <= 3; ++r) {
      const auto px = camera.Project(Eigen::Vector3d(x, 0.05 * r * hh, 0.0));
      if (!px) continue;
      const int u = static_cast<int>(std::floor(px->x())), v = static_cast<int>(std::floor(px->y()));
      if (u < 0 || v < 0 || u >= photo.cols || v >= photo.rows) continue;
      column.push_back(photo.at<uint8_t>(v, u));
    }
    std::nth_element(column.begin(), column.begin() + static_cast<long>(column.size() / 2), column.end());
    profile.push_back(column.empty() ? 0.0 : column[column.size() / 2]);
  }
  return profile;
}

std::pair<bool, bool> DetectMirrors(const std::vector<double>& profile, const std::vector<double>& flat) {
  LFD_REQUIRE(profile.size() == flat.size(), "mirrors: profiles of {} and {} samples", profile.size(), flat.size());
  if (flat.empty()) return {false, false};
  const double top = *std::max_element(flat.begin(), flat.end());
  int left = 0, right = 0;
  for (size_t i = 0; i < profile.size(); ++i) {
    if (flat[i] < 0.4 * top) continue;  // no flat field here
    if (profile[i] > 1.5 * flat[i]) (2 * i < profile.size() ? left : right) += 1;
  }
  // A reflected strip too narrow for the flat field (at the screen's very edge) still shows as
  // the module's light reaching the edge: light that gets there goes on into the mirror.
  const double own = *std::max_element(profile.begin(), profile.end());
  const bool at_left_edge = own > 0 && profile.front() > 0.25 * own, at_right_edge = own > 0 && profile.back() > 0.25 * own;
  return {left >= 4 || at_left_edge, right >= 4 || at_right_edge};  // 8 mm of twice the light, or light at the edge
}

std::pair<bool, bool> MirroredSides(const Display& display, int m) {
  const ModuleProjection& p = display.module(m);
  const double hw = display.screen_width_mm() / 2;
  bool left = false, right = false;
  for (int u = 0; u < p.width(); ++u) {
    const Eigen::Vector3d d = p.DirectionOfPixel(Eigen::Vector2d(u + 0.5, p.height() / 2.0));
    if (d.z() <= 0) continue;
    const double x = p.centre().x() - p.centre().z() / d.z() * d.x();
    left = left || (x < -hw && x > -3 * hw);
    right = right || (x > hw && x < 3 * hw);
  }
  return {display.mirrors() && left, display.mirrors() && right};
}

bool AllLightDirect(const Display& design, int m) {
  const CheckerboardLayout l = CheckerboardFor(design, m, PatternOptions{1 << 3, 0, 3});
  return l.first_column == 0 && l.last_column == design.module(m).width();
}

DisplayCalibrationResult CalibrateDisplay(const Display& design, const Camera& camera, const PhotoManifest& manifest,
                                          const std::filesystem::path& folder, const CalibrationOptions& o) {
  o.Check();
  DisplayCalibrationResult result;
  result.modules.resize(static_cast<size_t>(design.num_modules()));
  // One module a thread: OpenCV's own threads inside the detector would only contend with ours.
  const int opencv_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  struct Restore {
    int n;
    ~Restore() { cv::setNumThreads(n); }
  } restore{opencv_threads};
  // The flat field: the brightest, point by point, of the mirror photographs of the modules
  // whose light all lands directly.
  std::vector<double> flat;
  for (const CalibrationPhoto& p : manifest.photos) {
    if (p.pattern != "mirror" || p.module < 0 || p.module >= design.num_modules() || !AllLightDirect(design, p.module)) continue;
    try {
      const std::vector<double> profile = ScreenProfile(ReadImage(folder / p.file, cv::IMREAD_GRAYSCALE), camera, design);
      if (flat.empty()) flat.assign(profile.size(), 0.0);
      for (size_t i = 0; i < profile.size(); ++i) flat[i] = std::max(flat[i], profile[i]);
    } catch (const InputError&) {
      // That module's own entry says what is wrong with its photograph.
    }
  }
  ParallelFor(design.num_modules(), 1, [&](int64_t begin, int64_t end, int) {
    for (int64_t mi = begin; mi < end; ++mi) {
      const int m = static_cast<int>(mi);
      ModuleCalibration& c = result.modules[static_cast<size_t>(m)];
      c.module = m;
      const CalibrationPhoto* board = nullptr;
      const CalibrationPhoto* mirror = nullptr;
      for (const CalibrationPhoto& p : manifest.photos) {
        if (p.module != m) continue;
        (p.pattern == "checkerboard" ? board : mirror) = &p;
      }
      try {
        if (mirror && !flat.empty()) {
          const auto [left, right] = DetectMirrors(ScreenProfile(ReadImage(folder / mirror->file, cv::IMREAD_GRAYSCALE), camera, design), flat);
          c.mirrored_left = left;
          c.mirrored_right = right;
        }
        LFD_REQUIRE(board, "module {}: no checkerboard photograph in {}", m, (folder / "photos.json").string());
        const std::string file = (folder / board->file).string();
        const cv::Mat photo = ReadImage(folder / board->file, cv::IMREAD_GRAYSCALE);
        std::vector<cv::Point2f> expected = board->board.Corners();
        const ModuleProjection& dm = design.module(m);
        const auto design_screen = [&](const cv::Point2f& u) {
          const Eigen::Vector3d dir = dm.DirectionOfPixel(Eigen::Vector2d(u.x, u.y));
          const double t = -dm.centre().z() / dir.z();
          return Eigen::Vector2d(dm.centre().x() + t * dir.x(), dm.centre().y() + t * dir.y());
        };
        // The detector looks where the design puts the board (its outer squares and a margin
        // for how far the design may be off): the time it takes grows with the area.
        cv::Rect search;
        for (const cv::Point2f& u : {cv::Point2f(board->board.x0, board->board.y0),
                                     cv::Point2f(board->board.x0 + board->board.squares_x * board->board.square_px, board->board.y0),
                                     cv::Point2f(board->board.x0, board->board.y0 + board->board.squares_y * board->board.square_px),
                                     cv::Point2f(board->board.x0 + board->board.squares_x * board->board.square_px,
                                                 board->board.y0 + board->board.squares_y * board->board.square_px)}) {
          const Eigen::Vector2d s = design_screen(u);
          if (const auto px = camera.Project(Eigen::Vector3d(s.x(), s.y(), 0.0))) {
            const cv::Rect point(static_cast<int>(px->x()), static_cast<int>(px->y()), 1, 1);
            search = search.area() == 0 ? point : (search | point);
          }
        }
        const int margin = 40 + static_cast<int>(0.08 * std::max(search.width, search.height));
        search = cv::Rect(search.x - margin, search.y - margin, search.width + 2 * margin, search.height + 2 * margin) &
                 cv::Rect(0, 0, photo.cols, photo.rows);
        if (search.area() == 0) search = cv::Rect(0, 0, photo.cols, photo.rows);
        std::vector<cv::Point2f> found;
        LFD_REQUIRE(cv::findChessboardCornersSB(photo(search), board->board.InnerCorners(), found, cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY),
                    "module {}: {}: the {}×{}-corner checkerboard was not found", m, file, board->board.InnerCorners().width,
                    board->board.InnerCorners().height);
        for (cv::Point2f& f : found) f += cv::Point2f(static_cast<float>(search.x), static_cast<float>(search.y));
        // OpenCV may list the corners from the other end: take the order the design predicts.
        std::vector<Eigen::Vector2d> screen;
        for (const cv::Point2f& f : found) {
          const auto s = ScreenPointOf(camera, Eigen::Vector2d(f.x + 0.5, f.y + 0.5));  // OpenCV's pixel centres are integers
          LFD_REQUIRE(s, "module {}: {}: a corner's camera ray misses the screen plane", m, file);
          screen.push_back(*s);
        }
        double forward = 0, backward = 0;
        for (size_t k = 0; k < screen.size(); ++k) {
          forward += (screen[k] - design_screen(expected[k])).norm();
          backward += (screen[k] - design_screen(expected[expected.size() - 1 - k])).norm();
        }
        if (backward < forward) std::reverse(expected.begin(), expected.end());
        std::vector<Eigen::Vector2d> pixels;
        for (const cv::Point2f& e : expected) pixels.emplace_back(e.x, e.y);
        const bool left = c.mirrored_left, right = c.mirrored_right;
        c = FitModule(design, m, screen, pixels, o);
        c.mirrored_left = left;
        c.mirrored_right = right;
        if (!c.calibrated && c.why.rfind("module", 0) != 0) c.why = fmt::format("module {}: {}: {}", m, file, c.why);
      } catch (const InputError& e) {
        c.calibrated = false;
        c.why = e.what();
      }
    }
  });
  return result;
}

nlohmann::json DisplayCalibrationResult::DisplayJson(const JsonValue& design_json, const Display& design) const {
  nlohmann::json out = design_json.raw();
  nlohmann::json list = nlohmann::json::array(), records = nlohmann::json::array(), fallbacks = nlohmann::json::array();
  for (const ModuleCalibration& c : modules) {
    const ModuleProjection& d = design.module(c.module);
    const Eigen::Matrix<double, 3, 4>& p = c.calibrated ? c.projection : d.pixel_from_display();
    const CubicWarp& warp = c.calibrated ? c.warp : d.warp();
    nlohmann::json rows = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) rows.push_back({p(r, 0), p(r, 1), p(r, 2), p(r, 3)});
    list.push_back({{"resolution", {d.width(), d.height()}},
                    {"projection", rows},
                    {"centre_mm", {d.centre().x(), d.centre().y(), d.centre().z()}},
                    {"warp", {{"u", warp.du}, {"v", warp.dv}}}});
    nlohmann::json r = {{"module", c.module}, {"calibrated", c.calibrated}, {"corners", c.corners}, {"outliers", c.outliers},
                        {"rms_projection_px", c.rms_projection_px}, {"rms_px", c.rms_px},
                        {"mirrored", {{"left", c.mirrored_left}, {"right", c.mirrored_right}}}};
    if (!c.calibrated) {
      r["why"] = c.why;
      fallbacks.push_back(c.module);
    }
    records.push_back(r);
  }
  out["modules"] = {{"list", list}};
  out["name"] = design.name() + "-calibrated";
  out["screen"]["horizontal_diffusion_deg"] = design.horizontal_diffusion_deg();
  out["calibration"] = {{"design", design.name()}, {"fallback_modules", fallbacks}, {"modules", records}};
  return out;
}

}  // namespace lfd

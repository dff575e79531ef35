// lfd study all-in-focus: the figures of docs/all-in-focus.md (issue 10) in one run — depth
// against the ray tracer's truth and emulated views of all-in-focus beside plain conversion on
// the built-in scenes, the brute-force sweep beside coarse-to-fine, all-in-focus from k cameras
// beside plain from about 5k, depth on the HCI benchmark's rows beside OpenCV's StereoSGBM, and
// the Middlebury metric check. Writes study.json, all-in-focus.md and pictures to --out.
#include <cmath>
#include <cstdio>
#include <memory>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/cli/commands.h"
#include "lfd/display/display_json.h"
#include "lfd/emulate/conversion_quality.h"
#include "lfd/emulate/metrics.h"
#include "lfd/lightfield/all_in_focus.h"
#include "lfd/lightfield/camera_depth.h"
#include "lfd/lightfield/conversion_table.h"
#include "lfd/lightfield/plain_converter.h"
#include "lfd/lightfield/stereo_metrics.h"
#include "lfd/display/display_geometry.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/render_outputs.h"
#include "lfd/scene/renderers.h"
#include "lfd/scene/scene_json.h"
#include "lfd/util/depth_picture.h"
#include "lfd/util/output_files.h"
#include "lfd/util/image_grid.h"
#include "lfd/util/image_io.h"
#include "lfd/util/json.h"
#include "lfd/util/log.h"
#include "lfd/util/parallel.h"
#include "lfd/util/timer.h"

namespace lfd::cli {
namespace {

struct StudyOptions {
  std::string out;
  std::string display = "lfd72";
  std::string rig = "linear18";
  std::vector<std::string> scenes = {"default", "towers", "layers", "courtyard"};
  std::vector<int> aif_counts = {4, 6, 9, 12};  // camera counts of the camera-count study (plain: 5×)
  std::string data = "../shared/data";
  bool quick = false;  // fewer eyes, no SSIM, no camera-count study (for tests)
  int pixel_samples = PixelSampling::kGroundTruthPerAxis;  // rays a pixel side in every ray-traced picture
  std::string aif_options;  // an all-in-focus options file for every sweep of the study (empty: the defaults)
};


std::vector<cv::Mat> Capture(const Scene& scene, const Rig& rig, const PixelSampling& sampling) {
  const RayTracer tracer(scene, Sim3d());
  std::vector<cv::Mat> images;
  for (const Camera& c : rig.cameras) images.push_back(RenderCamera(tracer, c, sampling).colour);
  return images;
}

struct AifRun {
  ModuleImages images;
  std::vector<cv::Mat> depth;
  double seconds = 0;
  double depth_min = 0, depth_max = 0, step = 0;
  int planes = 0;
  bool inverse = false;
};

// `true_depth` (all modules' ray-traced depth): also the colour rule at that depth, clamped to
// the range (no hit: the screen), into `at_true_depth` — from the same pyramids, after the clock.
AifRun RunAllInFocus(const ConversionGeometry& g, const std::vector<cv::Mat>& cameras, int first, int last,
                     const AllInFocusOptions& options, const std::vector<cv::Mat>* true_depth = nullptr,
                     ModuleImages* at_true_depth = nullptr) {
  AifRun r;
  // A node's few modules keep their plans (built before the clock starts, as a node does once);
  // a whole display's are built per module, inside the time.
  const bool node = last - first <= 8;
  AllInFocusConverter converter(g, first, last, options,
                                node ? AllInFocusConverter::Plans::kKeep : AllInFocusConverter::Plans::kPerCall);
  if (node) {
    converter.PlanAll();
    converter.Prepare(cameras);  // the scene's range and the plans, once per node
  }
  r.images.images.resize(static_cast<size_t>(g.display->num_modules()));
  Timer timer;
  converter.Prepare(cameras);
  r.depth_min = converter.depth_min_mm();
  r.depth_max = converter.depth_max_mm();
  r.planes = converter.planes();
  r.inverse = converter.spacing().inverse_origin.has_value();
  // Depth is scored against one tolerance whatever range and spacing the sweep chose: the plane
  // step of `planes` evenly over the display's comfortable range (7.9 mm on lfd72).
  r.step = (g.display->comfortable_front_mm() + g.display->comfortable_back_mm()) / (options.sweep.planes - 1);
  DepthSweepResult result;
  for (int m = first; m < last; ++m) {
    converter.Convert(m, &result);
    r.images.images[static_cast<size_t>(m)] = result.colour.clone();
    r.depth.push_back(result.depth.clone());
  }
  r.seconds = timer.ElapsedSeconds();
  if (true_depth) {
    at_true_depth->images.resize(r.images.images.size());
    for (int m = first; m < last; ++m) {
      cv::Mat z = (*true_depth)[static_cast<size_t>(m)].clone();
      for (float& v : cv::Mat_<float>(z)) v = std::isfinite(v) ? std::clamp<float>(v, r.depth_min, r.depth_max) : 0.0f;
      converter.ColourAtDepth(m, z, &at_true_depth->images[static_cast<size_t>(m)]);
    }
  }
  return r;
}

ModuleImages RunPlain(const ConversionGeometry& g, const std::vector<cv::Mat>& cameras) {
  const ConversionTable table = ConversionTable::Build(g, 0, g.display->num_modules());
  const GatherPlan plan(table, *g.rig);
  ModuleImages out;
  out.images.resize(static_cast<size_t>(g.display->num_modules()));
  for (int m = 0; m < g.display->num_modules(); ++m) plan.Convert(m, cameras, &out.images[static_cast<size_t>(m)]);
  return out;
}

// Depth against the truth over rays with a finite true depth: bad rays (|Δz| > two plane
// steps, the true depth clamped to the swept range) and mean |Δz|; `outside`: the share of
// those rays whose true depth lies outside the range.
struct DepthScore {
  int64_t rays = 0;
  double bad = 0, mae_mm = 0, outside = 0;
};
DepthScore ScoreDepth(const std::vector<cv::Mat>& estimate, const std::vector<cv::Mat>& truth, int first, double lo,
                      double hi, double step) {
  DepthScore s;
  int64_t bad = 0, outside = 0;
  double sum = 0;
  for (size_t k = 0; k < estimate.size(); ++k) {
    const cv::Mat& e = estimate[k];
    const cv::Mat& t = truth[k + static_cast<size_t>(first)];
    for (int y = 0; y < t.rows; ++y) {
      for (int x = 0; x < t.cols; ++x) {
        const float z = t.at<float>(y, x), ze = e.at<float>(y, x);
        if (!std::isfinite(z) || !std::isfinite(ze)) continue;
        ++s.rays;
        if (z < lo || z > hi) ++outside;
        const double d = std::abs(ze - std::clamp<double>(z, lo, hi));
        sum += d;
        if (d > 2 * step) ++bad;
      }
    }
  }
  if (s.rays) {
    s.bad = static_cast<double>(bad) / s.rays;
    s.mae_mm = sum / s.rays;
    s.outside = static_cast<double>(outside) / s.rays;
  }
  return s;
}

nlohmann::json EyesJson(const ViewScores& v) {
  nlohmann::json eyes = nlohmann::json::array();
  for (const EyeQuality& e : v.eyes) {
    eyes.push_back({{"eye_mm", {e.eye.x(), e.eye.y(), e.eye.z()}}, {"psnr", e.vs_truth.psnr_db}, {"ssim", e.vs_truth.ssim}});
  }
  return eyes;
}

std::string EyeRow(const std::string& name, const ViewScores& v) {
  std::string row = "| " + name + " |";
  for (const EyeQuality& e : v.eyes) row += fmt::format(" {:.2f} / {:.3f} |", e.vs_truth.psnr_db, e.vs_truth.ssim);
  return row + fmt::format(" **{:.2f}** |\n", v.mean_vs_truth.psnr_db);
}

struct Study {
  explicit Study(const StudyOptions& options)
      : o(options), staging(options.out, output_kind::kStudy), dir(staging.path()), d(LoadDisplay(o.display)),
        options_(o.aif_options.empty() ? AllInFocusOptions() : AllInFocusOptionsFromJson(JsonValue::Load(o.aif_options))) {}

  void Run() {
    // Only the measured part: scripts/all_in_focus_report.sh puts it after docs/all-in-focus.md's
    // hand-written method, which no run changes.
    md = "# Measured\n\nDisplay " + d.name() + ", rig " + o.rig + " (cameras on the observer line), frame 0.\n\n";
    for (const std::string& s : o.scenes) SceneStudy(s);
    if (!o.quick) CameraCount();
    Hci();
    Middlebury();
    json["all_in_focus_options"] = AllInFocusOptionsToJson(options_);
    WriteJsonFile(dir / "study.json", json);
    WriteFileAtomic(dir / "all-in-focus.md", md);
    staging.Commit();
    std::printf("%s", md.c_str());
  }

  void SceneStudy(const std::string& name) {
    const Scene scene = LoadScene(name);
    const Rig rig = PlaceRigOnObserverLine(LoadRig(o.rig), scene, d);
    const ConversionGeometry g{&d, &rig, DisplayFromWorld(scene, d)};
    const std::vector<cv::Mat> cameras = Capture(scene, rig, PixelSampling{o.pixel_samples});
    // The truth: every module traced, with its depth.
    ModuleImages truth;
    std::vector<cv::Mat> truth_depth;
    {
      const RayTracer tracer(scene, g.display_from_world);
      for (int m = 0; m < d.num_modules(); ++m) {
        RenderedImage r = RenderModule(tracer, d, m, {}, PixelSampling{o.pixel_samples});
        truth.images.push_back(r.colour);
        truth_depth.push_back(r.depth);
      }
    }
    ConversionQualityOptions q;
    q.eyes = o.quick ? 3 : 5;
    q.ssim = !o.quick;
    q.pixel_samples = o.pixel_samples;
    const QualityReference reference = MakeQualityReference(scene, d, q, &truth);
    ModuleImages oracle;  // the colour rule at the ray tracer's depth
    const AifRun aif = RunAllInFocus(g, cameras, 0, d.num_modules(), options_, &truth_depth, &oracle);
    const ViewScores aif_scores = ScoreModuleImages(d, aif.images, reference, q);
    const ViewScores plain_scores = ScoreModuleImages(d, RunPlain(g, cameras), reference, q);
    const ViewScores oracle_scores = ScoreModuleImages(d, oracle, reference, q);
    const DepthScore depth = ScoreDepth(aif.depth, truth_depth, 0, aif.depth_min, aif.depth_max, aif.step);

    nlohmann::json j = {{"scene", name},
                        {"cameras", rig.cameras.size()},
                        {"depth", {{"rays", depth.rays}, {"bad_ray_rate", depth.bad}, {"mean_abs_error_mm", depth.mae_mm},
                                   {"outside_range", depth.outside}, {"plane_step_mm", aif.step},
                                   {"swept_mm", {aif.depth_min, aif.depth_max}}, {"planes", aif.planes}}},
                        {"all_in_focus_s", aif.seconds},
                        {"all_in_focus", {{"mean_psnr", aif_scores.mean_vs_truth.psnr_db}, {"eyes", EyesJson(aif_scores)}}},
                        {"plain", {{"mean_psnr", plain_scores.mean_vs_truth.psnr_db}, {"eyes", EyesJson(plain_scores)}}},
                        {"colour_at_true_depth",
                         {{"mean_psnr", oracle_scores.mean_vs_truth.psnr_db}, {"eyes", EyesJson(oracle_scores)}}}};
    md += fmt::format("## {}\n\nDepth along the display rays against the ray tracer ({} rays with a hit; swept over {:.0f} … "
                      "{:.0f} mm in {} planes{}; {:.1f}% of the rays truly outside that range, scored against its end): "
                      "**bad-ray rate {:.1f}%** (|Δz| > 2 × {:.1f} mm, two plane steps over the comfortable range), "
                      "**mean |Δz| {:.1f} mm**. All 72 modules in "
                      "{:.1f} s (each module's rays planned, one at a time).\n\nEmulated eyes on the observer line, PSNR (dB) / SSIM against the emulated ray-traced "
                      "module images:\n\n| method |",
                      name, depth.rays, aif.depth_min, aif.depth_max, aif.planes, aif.inverse ? " evenly in inverse depth" : "",
                      100 * depth.outside, 100 * depth.bad, aif.step,
                      depth.mae_mm, aif.seconds);
    for (const EyeQuality& e : aif_scores.eyes) md += fmt::format(" eye x = {:.0f} |", e.eye.x());
    md += " mean PSNR |\n|---|";
    for (size_t k = 0; k <= aif_scores.eyes.size(); ++k) md += "---|";
    md += "\n" + EyeRow("plain", plain_scores) + EyeRow("all-in-focus", aif_scores) +
          EyeRow("colour rule at the true depth", oracle_scores) + "\n";
    // Pictures: the central module's depth (found | true) and the central eye (truth | plain | aif).
    const int m = d.num_modules() / 2;
    const size_t c = aif_scores.eyes.size() / 2;
    WritePng(dir / fmt::format("{}_depth.png", name),
             ImageGrid({DepthPicture(aif.depth[static_cast<size_t>(m)], aif.depth_max, aif.depth_min),
                        DepthPicture(truth_depth[static_cast<size_t>(m)], aif.depth_max, aif.depth_min)}, 2, 0));
    WriteJpeg(dir / fmt::format("{}_eye.jpg", name),
             ImageGrid({reference.emulated_truth[c], plain_scores.views[c], aif_scores.views[c]}, 3, 0));
    md += fmt::format("![{0} depth](images/aif_{0}_depth.png)\n\n*Module {1}: depth found (left) and true (right), "
                      "near red, far blue.*\n\n![{0} eye](images/aif_{0}_eye.jpg)\n\n*Central eye: truth, plain, "
                      "all-in-focus.*\n\n",
                      name, m);
    if (name == o.scenes.front()) BruteForce(g, cameras, truth_depth, &j);
    json["scenes"].push_back(j);
  }

  // (a) The brute-force reference with the same cost, on one node's four modules.
  void BruteForce(const ConversionGeometry& g, const std::vector<cv::Mat>& cameras, const std::vector<cv::Mat>& truth,
                  nlohmann::json* j) {
    const auto [first, last] = d.ModulesOfNode(d.num_nodes() / 2);
    AllInFocusOptions brute = options_;
    brute.sweep.levels = 1;
    brute.sweep.finest_level = 0;
    const AifRun fine = RunAllInFocus(g, cameras, first, last, options_);
    const AifRun full = RunAllInFocus(g, cameras, first, last, brute);
    const DepthScore a = ScoreDepth(fine.depth, truth, first, fine.depth_min, fine.depth_max, fine.step);
    const DepthScore b = ScoreDepth(full.depth, truth, first, full.depth_min, full.depth_max, full.step);
    (*j)["brute_force"] = {{"modules", {first, last}}, {"coarse_to_fine_s", fine.seconds}, {"brute_force_s", full.seconds},
                           {"coarse_to_fine_bad", a.bad}, {"brute_force_bad", b.bad}};
    SgbmPeer(g, cameras, truth, fine, first, last, j);
    md += fmt::format("Brute force (every plane at full resolution, same cost) against coarse-to-fine on node {}'s "
                      "modules {}–{}: **{:.1f}× faster** ({:.2f} s against {:.2f} s, pyramids included), bad-ray rate "
                      "{:.1f}% against {:.1f}% (coarse-to-fine {:+.1f} points).\n\n",
                      d.num_nodes() / 2, first, last - 1, full.seconds / fine.seconds, fine.seconds, full.seconds,
                      100 * a.bad, 100 * b.bad, 100 * (a.bad - b.bad));
  }

  // (b) StereoSGBM on the rig's adjacent camera pairs (parallel cameras along x: already
  // rectified), set up as its documentation suggests (MODE_SGBM_3WAY, a matcher made once),
  // each left camera's disparity turned into camera depth Z = f·B/d, and each display ray's
  // depth taken where the point on it at a plane agrees best with the depth map of the camera
  // nearest to the ray (128 planes evenly over our range). Quality and time on the same modules.
  void SgbmPeer(const ConversionGeometry& g, const std::vector<cv::Mat>& cameras, const std::vector<cv::Mat>& truth,
                const AifRun& ours, int first, int last, nlohmann::json* j) {
    const Rig& rig = *g.rig;
    std::vector<int> order(rig.cameras.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      return rig.cameras[static_cast<size_t>(a)].Centre().x() < rig.cameras[static_cast<size_t>(b)].Centre().x();
    });
    Timer timer;
    // 64 disparities (linear18 on lfd72 needs about 60), fewer for cameras under 128 px wide.
    const int disparities = std::clamp(rig.cameras[0].width / 2 / 16 * 16, 16, 64);
    cv::Ptr<cv::StereoSGBM> sgbm =
        cv::StereoSGBM::create(0, disparities, 5, 8 * 25, 32 * 25, 1, 0, 10, 100, 2, cv::StereoSGBM::MODE_SGBM_3WAY);
    std::vector<cv::Mat> depth(rig.cameras.size());  // camera z (world unit) of the left camera of each pair
    for (size_t k = 0; k + 1 < order.size(); ++k) {
      const Camera& left = rig.cameras[static_cast<size_t>(order[k])];
      const Camera& right = rig.cameras[static_cast<size_t>(order[k + 1])];
      cv::Mat l, r, d16;
      cv::cvtColor(cameras[static_cast<size_t>(order[k])], l, cv::COLOR_BGR2GRAY);
      cv::cvtColor(cameras[static_cast<size_t>(order[k + 1])], r, cv::COLOR_BGR2GRAY);
      sgbm->compute(l, r, d16);
      const double fb = left.K(0, 0) * (right.Centre() - left.Centre()).norm();
      cv::Mat z(d16.size(), CV_32F);
      for (int y = 0; y < d16.rows; ++y)
        for (int x = 0; x < d16.cols; ++x) {
          const int16_t v = d16.at<int16_t>(y, x);
          z.at<float>(y, x) = v > 0 ? static_cast<float>(fb * 16.0 / v) : std::numeric_limits<float>::quiet_NaN();
        }
      depth[static_cast<size_t>(order[k])] = z;
    }
    const double sgbm_s = timer.ElapsedSeconds();
    timer.Restart();
    const Sim3d world_from_display = g.display_from_world.Inverse();
    const int planes = options_.sweep.planes;
    std::vector<cv::Mat> found;
    for (int m = first; m < last; ++m) {
      const ModuleProjection& p = d.module(m);
      cv::Mat z(p.height(), p.width(), CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
      ParallelFor(p.height(), 8, [&](int64_t begin, int64_t end, int) {
        for (int64_t y = begin; y < end; ++y) {
          for (int x = 0; x < p.width(); ++x) {
            const auto ray = RenderingRayOfPixel(d, m, Eigen::Vector2d(x + 0.5, y + 0.5));
            if (!ray) continue;
            // The camera nearest to the ray among those with a depth map.
            const Eigen::Vector3d o = world_from_display * ray->origin;
            const Eigen::Vector3d dir = (world_from_display * (ray->origin + ray->direction) - o).normalized();
            int best_camera = -1;
            double best_distance = 1e300;
            for (size_t c = 0; c < rig.cameras.size(); ++c) {
              if (depth[c].empty()) continue;
              const double dist = (rig.cameras[c].Centre() - o).cross(dir).norm();
              if (dist < best_distance) {
                best_distance = dist;
                best_camera = static_cast<int>(c);
              }
            }
            const Camera& cam = rig.cameras[static_cast<size_t>(best_camera)];
            const cv::Mat& dm = depth[static_cast<size_t>(best_camera)];
            double best_error = 1e300, best_z = 0.0;
            for (int k = 0; k < planes; ++k) {
              const double zd = ours.depth_min + (ours.depth_max - ours.depth_min) * k / (planes - 1);
              const Eigen::Vector3d pw = world_from_display * ray->At(RayParameterAtZ(*ray, zd));
              const auto px = cam.Project(pw);
              if (!px || px->x() < 0 || px->y() < 0 || px->x() >= cam.width || px->y() >= cam.height) continue;
              const float zs = dm.at<float>(static_cast<int>(px->y()), static_cast<int>(px->x()));
              if (!std::isfinite(zs)) continue;
              const double err = std::abs((cam.camera_from_world.rotation * pw + cam.camera_from_world.translation).z() - zs);
              if (err < best_error) {
                best_error = err;
                best_z = zd;
              }
            }
            z.at<float>(static_cast<int>(y), x) = static_cast<float>(best_z);
          }
        }
      });
      found.push_back(z);
    }
    const double reproject_s = timer.ElapsedSeconds();
    const DepthScore peer = ScoreDepth(found, truth, first, ours.depth_min, ours.depth_max, ours.step);
    const DepthScore mine = ScoreDepth(ours.depth, truth, first, ours.depth_min, ours.depth_max, ours.step);
    (*j)["stereo_sgbm_peer"] = {{"sgbm_s", sgbm_s}, {"reproject_s", reproject_s}, {"bad_ray_rate", peer.bad},
                                {"mean_abs_error_mm", peer.mae_mm}, {"ours_bad_ray_rate", mine.bad}, {"ours_s", ours.seconds}};
    md += fmt::format("StereoSGBM peer on the same modules (17 adjacent pairs, MODE_SGBM_3WAY, each display ray's depth "
                      "where the nearest camera's depth map agrees): bad-ray rate **{:.1f}%** (mean |Δz| {:.1f} mm) "
                      "against ours {:.1f}% ({:.1f} mm); time {:.2f} s for the 17 pairs + {:.2f} s reprojecting "
                      "(straightforward, not optimised), against {:.2f} s for our whole node frame.\n\n",
                      100 * peer.bad, peer.mae_mm, 100 * mine.bad, mine.mae_mm, sgbm_s, reproject_s, ours.seconds);
  }

  // All-in-focus from k cameras against plain from 5k on the same baseline (thesis 8.1.1).
  void CameraCount() {
    const Scene scene = LoadScene(o.scenes.front());
    ConversionQualityOptions q;
    q.ssim = false;
    q.pixel_samples = o.pixel_samples;
    const QualityReference reference = MakeQualityReference(scene, d, q);
    md += "## Camera count\n\nScene " + scene.name +
          ", 640×480 cameras spread over the display's field of view on the observer line; mean PSNR (dB) of five "
          "emulated eyes against the emulated truth.\n\n| cameras | all-in-focus | plain from 5× the cameras | plain |\n"
          "|---|---|---|---|\n";
    struct CountRow {
      int cameras;
      double aif, plain5;
    };
    std::vector<CountRow> rows;
    for (int k : o.aif_counts) {
      auto measure = [&](int n, bool aif) {
        const Rig rig = SpanningLinearRig(d, n, 640, 480);
        const Rig placed = PlaceRigOnObserverLine(rig, scene, d);
        const ConversionGeometry g{&d, &placed, DisplayFromWorld(scene, d)};
        const std::vector<cv::Mat> cameras = Capture(scene, placed, PixelSampling{o.pixel_samples});
        const ModuleImages images = aif ? RunAllInFocus(g, cameras, 0, d.num_modules(), options_).images
                                        : RunPlain(g, cameras);
        return ScoreModuleImages(d, images, reference, q).mean_vs_truth.psnr_db;
      };
      const double a = measure(k, true), p5 = measure(5 * k, false), p = measure(k, false);
      json["camera_count"].push_back({{"cameras", k}, {"all_in_focus", a}, {"plain_5x", p5}, {"plain", p}});
      md += fmt::format("| {} | {:.2f} | {:.2f} ({} cameras) | {:.2f} |\n", k, a, p5, 5 * k, p);
      rows.push_back({k, a, p5});
    }
    // Where all-in-focus from fewer cameras matches plain: for each plain rig, the fewest
    // cameras of this table with which all-in-focus scores at least as well.
    md += "\n";
    for (const auto& plain_row : rows) {
      const int n = 5 * plain_row.cameras;
      int match = 0;
      for (const auto& r : rows) {
        if (r.aif >= plain_row.plain5 && (match == 0 || r.cameras < match)) match = r.cameras;
      }
      md += match ? fmt::format("Plain from {} cameras ({:.2f} dB) is matched by all-in-focus from {} ({:.0f}% of the "
                                "data).\n",
                                n, plain_row.plain5, match, 100.0 * match / n)
                  : fmt::format("Plain from {} cameras ({:.2f} dB) is matched by none of these all-in-focus counts.\n",
                                n, plain_row.plain5);
    }
    md += "\n";
  }

  // Real data with ground truth: the HCI rows, our sweep on the centre view's rays beside
  // StereoSGBM on the centre pair.
  void Hci() {
    const std::filesystem::path root = std::filesystem::path(o.data) / "hci";
    if (!std::filesystem::exists(root)) {
      spdlog::warn("no HCI data at {}: skipping", root.string());
      return;
    }
    md += "## HCI 4D light field benchmark (centre row, 9 views)\n\nDisparity of the centre view Cam040 against "
          "gt_disp_lowres.pfm; bad pixels at |Δd| > 0.07 and 0.3 px (the benchmark's thresholds), MSE × 100. Data: "
          "Honauer, Johannsen, Kondermann, Goldluecke 2016 (CC BY-NC-SA 4.0).\n\n| scene | method | bad 0.07 | "
          "bad 0.3 | MSE×100 | time (s) |\n|---|---|---|---|---|---|\n";
    for (const char* scene : {"antinous", "backgammon"}) {
      const HciRow row = LoadHciRow(root / scene);
      // Two settings of the sweep on the centre view's rays against all eight other cameras:
      // every plane at full resolution, and coarse-to-fine with two levels (on these sub-pixel
      // disparities the coarser levels of the display's defaults lose the fine structure).
      auto sweep = [&](int levels, double* seconds) {
        Timer timer;
        cv::Mat disparity = SweepHciCentre(row, HciSweepOptions(levels));
        *seconds = timer.ElapsedSeconds();
        return disparity;
      };
      double full_s = 0, c2f_s = 0;
      const cv::Mat full = sweep(1, &full_s), c2f = sweep(2, &c2f_s);
      Timer timer;
      // StereoSGBM on (Cam040, Cam041): disparity d moves a point by −d into Cam041, so Cam040
      // is SGBM's left image; 1/16-pixel fixed point, negative disparities from −4.
      cv::Mat l, rr, sgbm16;
      cv::cvtColor(row.images[4], l, cv::COLOR_BGR2GRAY);
      cv::cvtColor(row.images[5], rr, cv::COLOR_BGR2GRAY);
      timer.Restart();
      auto sgbm = cv::StereoSGBM::create(-4, 16, 5, 8 * 25, 32 * 25, 1, 0, 5, 100, 1, cv::StereoSGBM::MODE_SGBM);
      sgbm->compute(l, rr, sgbm16);
      const double sgbm_s = timer.ElapsedSeconds();
      cv::Mat sgbm_d(sgbm16.size(), CV_32F);
      for (int y = 0; y < sgbm16.rows; ++y)
        for (int x = 0; x < sgbm16.cols; ++x) {
          const int16_t v = sgbm16.at<int16_t>(y, x);
          sgbm_d.at<float>(y, x) = v <= (-4 - 1) * 16 ? std::numeric_limits<float>::quiet_NaN() : v / 16.0f;
        }
      for (const auto& [method, disparity, seconds] :
           {std::tuple{"lfd sweep, 8 cameras, every plane at full resolution", &full, full_s},
            std::tuple{"lfd sweep, 8 cameras, coarse-to-fine (2 levels)", &c2f, c2f_s},
            std::tuple{"StereoSGBM (centre pair)", static_cast<const cv::Mat*>(&sgbm_d), sgbm_s}}) {
        const ErrorRates a = CompareDisparity(*disparity, row.truth, 0.07), b = CompareDisparity(*disparity, row.truth, 0.3);
        json["hci"].push_back({{"scene", scene}, {"method", method}, {"bad_0_07", a.bad_fraction},
                               {"bad_0_3", b.bad_fraction}, {"mse_x100", 100 * a.mse}, {"seconds", seconds}});
        md += fmt::format("| {} | {} | {:.1f}% | {:.1f}% | {:.2f} | {:.2f} |\n", scene, method, 100 * a.bad_fraction,
                          100 * b.bad_fraction, 100 * a.mse, seconds);
      }
      WritePng(dir / fmt::format("hci_{}.png", scene),
               ImageGrid({DepthPicture(full, 3.0, -3.0), DepthPicture(sgbm_d, 3.0, -3.0), DepthPicture(row.truth, 3.0, -3.0)}, 3, 0));
    }
    md += "\n![HCI](images/aif_hci_backgammon.png)\n\n*backgammon: lfd sweep (full resolution), StereoSGBM, truth.*\n\n";
  }

  void Middlebury() {
    const std::filesystem::path root = std::filesystem::path(o.data) / "middlebury";
    if (!std::filesystem::exists(root)) return;
    md += "## Middlebury metric check\n\nThe bad-pixel code reproduces the published figures of alg117 (PatchMatch "
          "Stereo), nonocc / all / disc at t = 1 (lightfield_test StereoMetrics checks all of them):\n\n| scene | "
          "nonocc | all | disc |\n|---|---|---|---|\n";
    for (const auto& [scene, scale] : {std::pair{"tsukuba", 16}, {"venus", 8}, {"teddy", 4}, {"cones", 4}}) {
      md += fmt::format("| {} |", scene);
      for (const char* mask : {"nonocc.png", "all.png", "disc.png"})
        md += fmt::format(" {:.2f} |", 100 * MiddleburyBadPixels(root / scene, root / scene / "alg117.png", scale, mask, 1.0));
      md += "\n";
    }
  }

  const StudyOptions o;
  StagingFolder staging;
  const std::filesystem::path& dir;
  const Display d;
  const AllInFocusOptions options_;  // every sweep's options (--options)
  nlohmann::json json = {{"scenes", nlohmann::json::array()}};
  std::string md;
};

}  // namespace

void AddStudyCommands(CLI::App& app) {
  CLI::App* study = app.add_subcommand("study", "Measured studies behind the docs");
  study->require_subcommand(1);
  auto o = std::make_shared<StudyOptions>();
  CLI::App* aif = study->add_subcommand("all-in-focus", "All-in-focus conversion against truth, plain, brute force and peers");
  aif->add_option("--out", o->out, "Output folder: study.json, all-in-focus.md, pictures")->required();
  aif->add_option("--display", o->display, "Display preset or JSON file")->capture_default_str();
  aif->add_option("--rig", o->rig, "Rig preset or JSON file")->capture_default_str();
  aif->add_option("--scene", o->scenes, "Scenes (repeatable)")->capture_default_str();
  aif->add_option("--counts", o->aif_counts, "Camera counts of the camera-count study")->capture_default_str();
  aif->add_option("--data", o->data, "The shared data folder (hci/, middlebury/)")->capture_default_str();
  aif->add_flag("--quick", o->quick, "Three eyes, no SSIM, no camera-count study");
  aif->add_option("--options", o->aif_options, "All-in-focus options file for every sweep (JSON, docs/all-in-focus.md)");
  AddPixelSamplesOption(aif, &o->pixel_samples);
  aif->callback([o] {
    RequireReplaceableOutputFolder(o->out, output_kind::kStudy);
    Study(*o).Run();
  });
  AddRetargetStudyCommand(*study);
}

}  // namespace lfd::cli

#include "lfd/retarget/retarget_function.h"

#include <gtest/gtest.h>

#include <numeric>

#include <opencv2/imgproc.hpp>

#include "lfd/display/display_json.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

// A deep placed scene on lfd72 (±500 mm): 1800 mm from −1000 to +800.
class RetargetFunctionTest : public ::testing::Test {
 protected:
  Display display = LoadDisplayPreset("lfd72");
  RetargetRanges ranges = MakeRetargetRanges(display, -1000, 800);
  RetargetOptions options;

  // Views with two textured objects at the given placed depths on an empty background.
  DepthSaliency TwoObjects(double z_a, double z_b) const {
    std::vector<SaliencyView> views;
    for (int v = 0; v < 3; ++v) {
      SaliencyView view;
      view.colour = cv::Mat(120, 160, CV_8UC3, cv::Scalar(0, 0, 0));
      view.depth = cv::Mat(120, 160, CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
      cv::randu(view.colour(cv::Rect(10, 10, 50, 50)), 0, 255);
      cv::randu(view.colour(cv::Rect(90, 40, 50, 50)), 0, 255);
      view.depth(cv::Rect(10, 10, 50, 50)).setTo(z_a);
      view.depth(cv::Rect(90, 40, 50, 50)).setTo(z_b);
      views.push_back(view);
    }
    return MeasureSaliency(views, ranges.scene_far, ranges.scene_near, display.observer().z(), options.saliency);
  }
};

void ExpectWithinBudget(const DepthRetarget& r, const RetargetRanges& g) {
  EXPECT_NEAR(r.DisplayZ(g.scene_far), g.display_far, 1e-9);
  EXPECT_NEAR(r.DisplayZ(g.scene_near), g.display_near, 1e-9);
  for (size_t i = 1; i < r.map().ys().size(); ++i) EXPECT_GT(r.map().ys()[i], r.map().ys()[i - 1]);
}

TEST_F(RetargetFunctionTest, LinearAndLogMapTheSceneRangeOntoTheBudget) {
  const DepthRetarget linear = MakeRetarget(RetargetMode::kLinear, display, ranges, {}, options).retarget;
  ExpectWithinBudget(linear, ranges);
  EXPECT_NEAR(linear.map().Slope(0), 1000.0 / 1800.0, 1e-12);
  const DepthRetarget log = MakeRetarget(RetargetMode::kLog, display, ranges, {}, options).retarget;
  ExpectWithinBudget(log, ranges);
  // Far compressed more than near, and the samples follow the closed form closely.
  EXPECT_LT(log.map().Slope(-900), log.map().Slope(700));
  const double cz = display.observer().z();
  const double b = 1000 / std::log((cz + 1000) / (cz - 800)), a = (cz - 500) - b * std::log(cz - 800);
  for (double z = -1000; z <= 800; z += 7.3) EXPECT_NEAR(log.DisplayZ(z), cz - (a + b * std::log(cz - z)), 0.1);
}

TEST_F(RetargetFunctionTest, AdaptiveGivesTheSalientClustersTheirDepthBack) {
  const DepthSaliency s = TwoObjects(-700, 500);
  // Only the two objects' clusters are salient.
  int salient = 0;
  for (double k : s.saliency) salient += k > 0;
  EXPECT_EQ(salient, 2);
  const RetargetResult r = MakeRetarget(RetargetMode::kAdaptive, display, ranges, s, options);
  ExpectWithinBudget(r.retarget, ranges);
  const DepthRetarget linear = MakeRetarget(RetargetMode::kLinear, display, ranges, {}, options).retarget;
  EXPECT_NEAR(r.retarget.map().Slope(-700), 1.0, 1e-9);  // kept at full depth: room enough for both
  EXPECT_NEAR(r.retarget.map().Slope(500), 1.0, 1e-9);
  EXPECT_LT(r.retarget.map().Slope(0), linear.map().Slope(0));  // empty space squeezed instead
  // Analysis JSON: clusters tile the budget in order.
  const nlohmann::json j = RetargetAnalysisJson(RetargetMode::kAdaptive, ranges, r, options.saliency.clusters);
  ASSERT_EQ(j["clusters"].size(), 16u);
  EXPECT_NEAR(j["clusters"][0]["display_from"].get<double>(), -500, 1e-9);
  EXPECT_NEAR(j["clusters"][15]["display_to"].get<double>(), 500, 1e-9);
  for (size_t i = 1; i < 16; ++i) {
    EXPECT_NEAR(j["clusters"][i]["display_from"].get<double>(), j["clusters"][i - 1]["display_to"].get<double>(), 1e-9);
  }
}

TEST_F(RetargetFunctionTest, PeaksStandOutOfAGroundSeenAtASlant) {
  // A textured ground whose depth runs evenly over the range with the image row, and one
  // textured object facing the viewer at −200 mm.
  SaliencyView view;
  view.colour = cv::Mat(240, 320, CV_8UC3);
  cv::randu(view.colour, 0, 255);
  view.depth = cv::Mat(240, 320, CV_32F);
  for (int y = 0; y < 240; ++y) view.depth.row(y).setTo(-1000 + 1800.0 * (y + 0.5) / 240);
  view.depth(cv::Rect(100, 20, 80, 60)).setTo(-200);
  SaliencyOptions plain = options.saliency;
  plain.peak_window = 0;
  plain.nearness_exponent = 0.0;
  SaliencyOptions peaks = plain;
  peaks.peak_window = 65;
  const DepthSaliency a = MeasureSaliency({view}, -1000, 800, display.observer().z(), plain);
  const DepthSaliency b = MeasureSaliency({view}, -1000, 800, display.observer().z(), peaks);
  const size_t object = static_cast<size_t>((-200 + 1000) / 1800.0 * 16);
  // Every pixel counts: the ground makes every cluster salient, the object's a little more.
  for (double k : a.saliency) EXPECT_GT(k, 0.0);
  // Above the running median: the object's cluster holds most of the saliency (the rest: ground
  // rows the object hides, which dip below their neighbours).
  const double share_a = a.saliency[object] / std::accumulate(a.saliency.begin(), a.saliency.end(), 0.0);
  const double share_b = b.saliency[object] / std::accumulate(b.saliency.begin(), b.saliency.end(), 0.0);
  EXPECT_LT(share_a, 0.3);
  EXPECT_GT(share_b, 0.75) << ::testing::PrintToString(b.saliency);
  EXPECT_NEAR(std::accumulate(b.surface.begin(), b.surface.end(), 0.0), 1.0, 1e-9);  // surface stays raw
}

TEST_F(RetargetFunctionTest, ASceneThatFitsIsOnlyMovedInside) {
  const RetargetRanges inside = MakeRetargetRanges(display, -300, 400);
  for (RetargetMode m : {RetargetMode::kLinear, RetargetMode::kLog, RetargetMode::kAdaptive}) {
    std::optional<DepthSaliency> s;
    if (m == RetargetMode::kAdaptive) s = TwoObjects(-200, 100);
    EXPECT_TRUE(MakeRetarget(m, display, inside, s, options).retarget.IsIdentity()) << RetargetModeName(m);
  }
  const RetargetRanges behind = MakeRetargetRanges(display, -900, -100);
  const DepthRetarget moved = MakeRetarget(RetargetMode::kLinear, display, behind, {}, options).retarget;
  EXPECT_NEAR(moved.DisplayZ(-900), -500, 1e-9);
  EXPECT_NEAR(moved.map().Slope(-500), 1.0, 1e-12);
}

TEST_F(RetargetFunctionTest, SmootherBoundsTheChangePerFrameAndKeepsTheConstraints) {
  const RetargetResult a = MakeRetarget(RetargetMode::kAdaptive, display, ranges, TwoObjects(-700, 500), options);
  const RetargetResult b = MakeRetarget(RetargetMode::kAdaptive, display, ranges, TwoObjects(-200, 0), options);
  RetargetSmoother smoother(5.0);
  DepthRetarget prev = smoother.Next(a.retarget);
  EXPECT_EQ(prev.map().ys(), a.retarget.map().ys());
  for (int f = 0; f < 400; ++f) {
    const DepthRetarget next = smoother.Next(b.retarget);
    double change = 0;
    for (size_t i = 0; i < next.map().ys().size(); ++i) {
      change = std::max(change, std::abs(next.map().ys()[i] - prev.map().ys()[i]));
    }
    EXPECT_LE(change, 5.0 + 1e-9);
    ExpectWithinBudget(next, ranges);
    prev = next;
  }
  EXPECT_EQ(prev.map().ys(), b.retarget.map().ys());  // arrives
}

TEST_F(RetargetFunctionTest, BadOptionsAndModesAreNamed) {
  auto message = [](const std::string& text) {
    try {
      RetargetOptionsFromJson(JsonValue::Parse(text, "opts.json"));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(R"({"clusters": 0})").find("clusters"), std::string::npos);
  EXPECT_NE(message(R"({"clusters": 10})").find("histogram_bins"), std::string::npos);  // 256 % 10
  EXPECT_NE(message(R"({"min_cluster_fraction": 2})").find("min_cluster_fraction"), std::string::npos);
  EXPECT_NE(message(R"({"springs": 2})").find("springs"), std::string::npos);
  EXPECT_EQ(message(R"({"clusters": 32, "max_change_mm_per_frame": 0})"), "no error");
  EXPECT_THROW(ParseRetargetMode("squash", "--retarget"), InputError);
  EXPECT_THROW(MakeRetargetRanges(display, 100, -100), InputError);
}

}  // namespace
}  // namespace lfd

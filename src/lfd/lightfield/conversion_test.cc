#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstring>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/display/display_json.h"
#include "lfd/emulate/metrics.h"
#include "lfd/lightfield/capture_frames.h"
#include "lfd/lightfield/conversion_table.h"
#include "lfd/lightfield/plain_converter.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/render_outputs.h"
#include "lfd/scene/renderers.h"
#include "lfd/util/file_io.h"
#include "lfd/util/output_files.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

struct CaptureSetup {
  Display display = LoadDisplayPreset("lfd72");
  Scene scene;
  Rig rig;
  Sim3d display_from_world;
  std::vector<cv::Mat> cameras;
  RayTracer* world_tracer = nullptr;

  CaptureSetup(const std::string& scene_name, Rig r) : scene(MakeBuiltinScene(scene_name)) {
    rig = PlaceRigOnObserverLine(r, scene, display);  // every module pixel finds its cameras
    display_from_world = DisplayFromWorld(scene, display);
    const RayTracer tracer(scene, Sim3d());
    for (const Camera& c : rig.cameras) cameras.push_back(RenderCamera(tracer, c).colour);
  }
  ConversionGeometry Geometry() const { return {&display, &rig, display_from_world}; }
  cv::Mat GroundTruthModule(int m) const {
    const RayTracer tracer(scene, display_from_world);
    return RenderModule(tracer, display, m).colour;
  }
};

TEST(PlainConversion, TableAndOnTheFlyGiveIdenticalImages) {
  const CaptureSetup s("default", LoadRigPreset("linear18"));
  const ConversionTable table = ConversionTable::Build(s.Geometry(), 34, 38);
  EXPECT_EQ(table.bytes(), 4u * 800 * 600 * 12);
  const EntryComputer computer(s.Geometry());
  cv::Mat reused, planned;
  const GatherPlan plan(table, s.rig);
  for (int m = 34; m < 38; ++m) {
    // The table path gathers with SIMD where the CPU has it, on the fly is scalar: the same.
    const cv::Mat a = ConvertModule(table, m, s.cameras);
    const cv::Mat b = ConvertModuleOnTheFly(computer, s.display, m, s.cameras);
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "module " << m;
    EXPECT_GT(cv::countNonZero(a.reshape(1)), static_cast<int>(a.total())) << "the module is lit";
    const uint8_t* buffer = reused.data;
    ConvertModule(table, m, s.cameras, &reused);
    EXPECT_EQ(cv::norm(a, reused, cv::NORM_INF), 0.0);
    if (m > 34) {
      EXPECT_EQ(reused.data, buffer) << "a node's image buffer is reused";
    }
    plan.Convert(m, s.cameras, &planned);
    EXPECT_EQ(cv::norm(a, planned, cv::NORM_INF), 0.0) << "gather plan, module " << m;
  }
  // The plan reads camera images by precomputed offsets: a view into a bigger image or one of
  // another size is refused.
  std::vector<cv::Mat> cropped = s.cameras;
  cv::Mat big(cropped[3].rows + 2, cropped[3].cols + 2, CV_8UC3);
  cropped[3] = big(cv::Rect(1, 1, cropped[3].cols, cropped[3].rows));
  EXPECT_THROW(plan.Convert(34, cropped, &planned), InputError);
  cropped[3] = cv::Mat(10, 10, CV_8UC3);
  EXPECT_THROW(plan.Convert(34, cropped, &planned), InputError);
}

TEST(PlainConversion, ScreenPlaneIsReproducedExactlyUpToResampling) {
  // On the screen plane, the screen point is the scene point: plain conversion is exact but
  // for resampling, whatever the camera spacing.
  for (bool distorted : {false, true}) {
    Rig rig = LoadRigPreset("linear18");
    if (distorted) {
      for (Camera& c : rig.cameras) c.distortion = {-0.12, 0.03, 0.0005, -0.0004, 0, 0, 0, 0};
    }
    const CaptureSetup s("screen", rig);
    const ConversionTable table = ConversionTable::Build(s.Geometry(), 20, 22);
    for (int m = 20; m < 22; ++m) {
      const cv::Mat converted = ConvertModule(table, m, s.cameras);
      const ImageMetrics q = CompareImages(s.GroundTruthModule(m), converted);
      std::printf("screen, %s cameras, module %d: PSNR %.2f dB\n", distorted ? "distorted" : "pinhole", m, q.psnr_db);
      EXPECT_GT(q.psnr_db, 35.0) << "module " << m << (distorted ? " (distorted cameras)" : "");
    }
  }
}

TEST(PlainConversion, EntriesPickCamerasOnEitherSideOfTheRay) {
  const CaptureSetup s("default", LoadRigPreset("linear18"));
  const EntryComputer computer(s.Geometry());
  const ConversionEntry e = computer.Compute(36, Eigen::Vector2d(400.5, 300.5));
  ASSERT_FALSE(e.empty());
  // Adjacent cameras of a linear rig, weights summing to one.
  EXPECT_EQ(std::abs(static_cast<int>(e.camera[0]) - static_cast<int>(e.camera[1])), 1);
  EXPECT_GT(e.weight0, 0);
}

class TableFiles : public testing::TempDirTest {};

TEST_F(TableFiles, SaveLoadAndRefuseMismatchOrCorruption) {
  const CaptureSetup s("default", LoadRigPreset("linear18"));
  const ConversionTable table = ConversionTable::Build(s.Geometry(), 0, 2);
  const auto file = dir_ / "t.lfdct";
  table.Save(file);
  const ConversionTable back = ConversionTable::Load(file, s.Geometry());
  ASSERT_EQ(back.entries(1).size(), table.entries(1).size());
  EXPECT_EQ(std::memcmp(back.entries(1).data(), table.entries(1).data(), table.entries(1).size() * 12), 0);

  const Display desk = LoadDisplayPreset("desk");
  EXPECT_THAT(testing::InputErrorMessage([&] { ConversionTable::Load(file, ConversionGeometry{&desk, &s.rig, s.display_from_world}); }),
              HasSubstr("another display"));
  Rig other = s.rig;
  other.cameras[3].K(0, 0) += 1.0;
  EXPECT_THAT(testing::InputErrorMessage([&] { ConversionTable::Load(file, ConversionGeometry{&s.display, &other, s.display_from_world}); }),
              HasSubstr("another rig"));
  // Flip one byte in the entries.
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(5000);
    f.put('\x5a');
  }
  EXPECT_THAT(testing::InputErrorMessage([&] { ConversionTable::Load(file, s.Geometry()); }), HasSubstr("corrupt"));
  std::filesystem::resize_file(file, 1000);
  EXPECT_THAT(testing::InputErrorMessage([&] { ConversionTable::Load(file, s.Geometry()); }), HasSubstr("truncated"));
  std::ofstream(dir_ / "junk.lfdct") << "hello";
  EXPECT_THAT(testing::InputErrorMessage([&] { ConversionTable::Load(dir_ / "junk.lfdct", s.Geometry()); }),
              HasSubstr("junk.lfdct"));
}

// Issue 26 item 6: a table is a regular file no larger than a table of every module of its
// display (a FIFO blocked the open; /dev/zero was read until the magic failed).
TEST_F(TableFiles, SpecialAndOversizedFilesAreRefused) {
  const CaptureSetup s("default", LoadRigPreset("linear18"));
  std::filesystem::create_symlink("/dev/zero", dir_ / "zero.lfdct");
  EXPECT_THAT(testing::InputErrorMessage([&] { ConversionTable::Load(dir_ / "zero.lfdct", s.Geometry()); }),
              HasSubstr("zero.lfdct: is a character device"));
  ASSERT_EQ(mkfifo((dir_ / "pipe.lfdct").c_str(), 0600), 0);
  EXPECT_THAT(testing::InputErrorMessage([&] { ConversionTable::Load(dir_ / "pipe.lfdct", s.Geometry()); }),
              HasSubstr("pipe.lfdct: is a FIFO"));
  const auto big = dir_ / "big.lfdct";
  std::ofstream(big).close();
  std::filesystem::resize_file(big, uint64_t{1} << 36);  // sparse: no disk space used
  // 64 GiB of zeros: refused at its first bytes, never read through (reading stops at the
  // header, and a table is never read past this display's modules).
  EXPECT_THAT(testing::InputErrorMessage([&] { ConversionTable::Load(big, s.Geometry()); }),
              HasSubstr("not an lfd conversion table"));
}

TEST_F(TableFiles, CaptureFolderErrorsNameTheFile) {
  LinearRigOptions o;
  o.count = 3;
  o.width = 64;
  o.height = 48;
  const Scene scene = MakeBuiltinScene("default");
  WriteRigCapture(scene, PlaceRigInScene(MakeLinearRig("small", o), scene), 1, dir_ / "cap");
  const CaptureFolder capture = OpenCapture(dir_ / "cap");
  EXPECT_EQ(ReadCaptureFrame(capture, 0).size(), 3u);
  EXPECT_THAT(testing::InputErrorMessage([&] { ReadCaptureFrame(capture, 1); }), HasSubstr("out of range"));
  std::filesystem::remove(dir_ / "cap" / "frames" / "000000" / "cam002.png");
  EXPECT_THAT(testing::InputErrorMessage([&] { ReadCaptureFrame(capture, 0); }), HasSubstr("cam002.png"));
  cv::Mat small(10, 10, CV_8UC3);
  cv::imwrite((dir_ / "cap" / "frames" / "000000" / "cam001.png").string(), small);
  EXPECT_THAT(testing::InputErrorMessage([&] { ReadCaptureFrame(capture, 0); }), HasSubstr("cam001.png"));
  const std::string good = ReadTextFile(dir_ / "cap" / "capture.json");
  std::ofstream(dir_ / "cap" / "capture.json") << "{\"format\": \"something\"}";
  EXPECT_THAT(testing::InputErrorMessage([&] { OpenCapture(dir_ / "cap"); }), HasSubstr("not an lfd capture"));
  // Every key is checked: a typo is named, not silently ignored.
  auto with = [&](const std::string& key, const nlohmann::json& value) {
    nlohmann::json j = nlohmann::json::parse(good);
    j[key] = value;
    WriteFileAtomic(dir_ / "cap" / "capture.json", j.dump());
    return testing::InputErrorMessage([&] { OpenCapture(dir_ / "cap"); });
  };
  EXPECT_THAT(with("vidoe", "videos/{camera}.mp4"), HasSubstr("vidoe"));
  EXPECT_THAT(with("frames", 0), HasSubstr("frames"));
  EXPECT_EQ(nlohmann::json::parse(good)["pixel_samples"], 1);  // the library's default: one ray a pixel
  EXPECT_THAT(with("pixel_samples", 0), HasSubstr("pixel_samples"));
  EXPECT_THAT(with("pixel_samples", "nine"), HasSubstr("pixel_samples"));
  EXPECT_THAT(with("cameras", {"cam000", "cam001"}), HasSubstr("cameras"));
  EXPECT_THAT(with("cameras", {"cam000", "cam001", "camXXX"}), HasSubstr("cameras[2]"));
  EXPECT_THAT(with("colour", "frames/{camera}.png"), HasSubstr("colour"));
  EXPECT_THAT(with("placement", {{"pitch", 3}}), HasSubstr("placement"));
  EXPECT_THAT(with("placement", {{"display_from_world", {{"scale", 1}, {"rotation_wxyz", {0, 0, 0, 0}},
                                                         {"translation", {0, 0, 0}}}}}),
              HasSubstr("placement.display_from_world.rotation_wxyz"));
  EXPECT_THAT(with("placement", {{"display_from_world", {{"scale", -1}, {"rotation_wxyz", {1, 0, 0, 0}},
                                                         {"translation", {0, 0, 0}}}}}),
              HasSubstr("scale"));
  // A quaternion slightly off unit length is normalised (hand-edited files round their digits).
  nlohmann::json j = nlohmann::json::parse(good);
  j["placement"] = {{"display_from_world", {{"scale", 2}, {"rotation_wxyz", {2, 0, 0, 0}}, {"translation", {0, 0, 0}}}}};
  WriteFileAtomic(dir_ / "cap" / "capture.json", j.dump());
  const CaptureFolder placed = OpenCapture(dir_ / "cap");
  ASSERT_TRUE(placed.display_from_world.has_value());
  EXPECT_NEAR(placed.display_from_world->rotation.norm(), 1.0, 1e-12);
  // A colour pattern other than the default is followed.
  std::filesystem::rename(dir_ / "cap" / "frames", dir_ / "cap" / "images");
  j = nlohmann::json::parse(good);
  j["colour"] = "images/{frame:06d}/{camera}.png";
  WriteFileAtomic(dir_ / "cap" / "capture.json", j.dump());
  EXPECT_THAT(testing::InputErrorMessage([&] { ReadCaptureFrame(OpenCapture(dir_ / "cap"), 0); }),
              HasSubstr("images/000000/cam001.png"));  // the small image written above
}

TEST(PlainConversion, LibraryCallersGetInputErrorsNotOutOfBoundsReads) {
  const Display display = LoadDisplayPreset("desk");
  LinearRigOptions o;
  o.count = 4;
  o.width = 64;
  o.height = 48;
  const Rig rig = MakeLinearRig("small", o);
  const Sim3d display_from_world(100.0, Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, -1000));
  const ConversionGeometry geometry{&display, &rig, display_from_world};
  const ConversionTable table = ConversionTable::Build(geometry, 0, 1);
  const GatherPlan plan(table, rig);
  const EntryComputer computer(geometry);
  const std::vector<cv::Mat> good(4, cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  cv::Mat out;
  plan.Convert(0, good, &out);
  EXPECT_EQ(cv::norm(out, ConvertModule(table, 0, good), cv::NORM_INF), 0.0);
  struct Case {
    std::string name;
    std::vector<cv::Mat> cameras;
    std::string expected;
  };
  std::vector<cv::Mat> small = good, grey = good, wide = good;
  small[2] = cv::Mat(40, 64, CV_8UC3);
  grey[1] = cv::Mat(48, 64, CV_8UC1);
  cv::Mat big(48, 128, CV_8UC3);
  wide[0] = big(cv::Rect(0, 0, 64, 48));  // right size, not continuous
  const std::vector<Case> cases = {{"too few", {good[0], good[1]}, "2 camera images, expected 4"},
                                   {"small", small, "camera 2 image is 64×40, expected 64×48"},
                                   {"grey", grey, "CV_8UC1"}};
  for (const Case& c : cases) {
    EXPECT_THAT(testing::InputErrorMessage([&] { ConvertModule(table, 0, c.cameras); }), HasSubstr(c.expected)) << c.name;
    EXPECT_THAT(testing::InputErrorMessage([&] { plan.Convert(0, c.cameras, &out); }), HasSubstr(c.expected)) << c.name;
    EXPECT_THAT(testing::InputErrorMessage([&] { ConvertModuleOnTheFly(computer, display, 0, c.cameras); }),
                HasSubstr(c.name == "small" ? "64×40" : c.expected))
        << c.name;
  }
  // A view into a larger image is fine for the table gather, not for the planned one.
  EXPECT_EQ(cv::norm(ConvertModule(table, 0, wide), ConvertModule(table, 0, [&] {
                       std::vector<cv::Mat> w = wide;
                       w[0] = w[0].clone();
                       return w;
                     }()), cv::NORM_INF),
            0.0);
  EXPECT_THAT(testing::InputErrorMessage([&] { plan.Convert(0, wide, &out); }), HasSubstr("continuous"));
  // A plan for another rig, and entries that point outside the images given.
  Rig other = rig;
  other.cameras[0].width = 80;
  EXPECT_THAT(testing::InputErrorMessage([&] { GatherPlan(table, other); }), HasSubstr("not the rig"));
  ConversionEntry e;
  e.camera[0] = 3;
  e.camera[1] = 9;
  e.u[0] = e.u[1] = e.v[0] = e.v[1] = 100;
  uint8_t bgr[3];
  EXPECT_THAT(testing::InputErrorMessage([&] { ApplyEntry(e, good, bgr); }), HasSubstr("outside"));
  e.camera[1] = 2;
  e.u[1] = 64 * 16;
  EXPECT_THAT(testing::InputErrorMessage([&] { ApplyEntry(e, good, bgr); }), HasSubstr("outside"));
  e.u[1] = 64 * 16 - 8;
  ApplyEntry(e, good, bgr);
  EXPECT_EQ(bgr[0], 1);
}

}  // namespace
}  // namespace lfd

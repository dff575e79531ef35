#include "lfd/capture/calibration_import.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "lfd/util/error.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

class CalibrationImport : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    // A converging rig with distortion: the source of truth the fixtures are written from.
    LinearRigOptions o;
    o.count = 4;
    o.converge = true;
    source_ = MakeLinearRig("src", o);
    for (size_t i = 0; i < source_.cameras.size(); ++i) {
      source_.cameras[i].distortion = {-0.1 * i, 0.01, 0.001, -0.002, 0.003, 0, 0, 0};
      source_.cameras[i].K(0, 0) += 3.0 * i;
    }
  }
  void Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }

  static void WriteCameraNode(cv::FileStorage& fs, const Camera& c, bool use_rvec) {
    Eigen::Matrix3d k = c.K;
    k(0, 2) -= 0.5;  // to OpenCV's pixel convention
    k(1, 2) -= 0.5;
    cv::Mat k_cv, r_cv, d_cv(1, 5, CV_64F, const_cast<double*>(c.distortion.data()));
    cv::eigen2cv(k, k_cv);
    cv::eigen2cv(Eigen::Matrix3d(c.camera_from_world.rotation.toRotationMatrix()), r_cv);
    fs << "image_width" << c.width << "image_height" << c.height << "camera_matrix" << k_cv
       << "distortion_coefficients" << d_cv.clone();
    if (use_rvec) {
      cv::Mat rvec;
      cv::Rodrigues(r_cv, rvec);
      fs << "rvec" << rvec;
    } else {
      fs << "R" << r_cv;
    }
    const Eigen::Vector3d& t = c.camera_from_world.translation;
    fs << "T" << (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
  }

  void ExpectSameProjections(const Rig& rig) {
    ASSERT_EQ(rig.cameras.size(), source_.cameras.size());
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-0.4, 0.4);
    for (size_t i = 0; i < rig.cameras.size(); ++i) {
      for (int n = 0; n < 50; ++n) {
        const Eigen::Vector3d p(u(rng), u(rng), u(rng));
        const auto a = source_.cameras[i].Project(p);
        const auto b = rig.cameras[i].Project(p);
        ASSERT_TRUE(a && b);
        EXPECT_LT((*a - *b).norm(), 1e-6) << "camera " << i;
      }
    }
  }

  Rig source_;
};

TEST_F(CalibrationImport, OpenCvOneFilePerCamera) {
  std::vector<std::filesystem::path> files;
  for (size_t i = 0; i < source_.cameras.size(); ++i) {
    const auto file = dir_ / ("cam" + std::to_string(i) + ".yml");
    cv::FileStorage fs(file.string(), cv::FileStorage::WRITE);
    WriteCameraNode(fs, source_.cameras[i], i % 2 == 0);
    fs.release();
    files.push_back(file);
  }
  const Rig rig = ImportOpenCvCalibration(files, "imported");
  EXPECT_EQ(rig.cameras[2].name, "cam2");
  ExpectSameProjections(rig);
}

TEST_F(CalibrationImport, OpenCvCameraSequenceInOneFile) {
  const auto file = dir_ / "rig.yaml";
  cv::FileStorage fs(file.string(), cv::FileStorage::WRITE);
  fs << "cameras" << "[";
  for (const Camera& c : source_.cameras) {
    fs << "{";
    WriteCameraNode(fs, c, false);
    fs << "}";
  }
  fs << "]";
  fs.release();
  ExpectSameProjections(ImportOpenCvCalibration({file}, "imported"));
}

TEST_F(CalibrationImport, ColmapText) {
  std::string cameras = "# Camera list\n# CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n";
  std::string images = "# Image list\n";
  for (size_t i = 0; i < source_.cameras.size(); ++i) {
    const Camera& c = source_.cameras[i];
    cameras += fmt::format("{} FULL_OPENCV {} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} "
                           "{:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n",
                           i + 1, c.width, c.height, c.K(0, 0), c.K(1, 1), c.K(0, 2), c.K(1, 2),
                           c.distortion[0], c.distortion[1], c.distortion[2], c.distortion[3],
                           c.distortion[4], c.distortion[5], c.distortion[6], c.distortion[7]);
    const auto& q = c.camera_from_world.rotation;
    const auto& t = c.camera_from_world.translation;
    // Written in reverse order: the importer sorts by image name.
    images = fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {} view{:02d}.png\n{}\n",
                         i + 1, q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z(), i + 1, i,
                         i == 1 ? "10.5 20.5 -1" : "") +
             images;
  }
  Write("cameras.txt", cameras);
  Write("images.txt", images);
  const Rig rig = ImportColmap(dir_, "colmap");
  EXPECT_EQ(rig.cameras[0].name, "view00.png");
  ExpectSameProjections(rig);
  // An image name that would become a path outside the capture folder is refused, with its line.
  std::string escaping = images;
  escaping.replace(escaping.find("view00.png"), 10, "../../x.png");
  Write("images.txt", escaping);
  EXPECT_THAT(testing::InputErrorMessage([&] { ImportColmap(dir_, "colmap"); }), HasSubstr("../../x.png"));
  std::string twice = images;
  twice.replace(twice.find("view00.png"), 10, "view01.png");
  Write("images.txt", twice);
  EXPECT_THAT(testing::InputErrorMessage([&] { ImportColmap(dir_, "colmap"); }), HasSubstr("unique"));
}

TEST_F(CalibrationImport, ColmapSimpleModels) {
  Write("cameras.txt", "1 SIMPLE_PINHOLE 100 80 90 50 40\n2 PINHOLE 100 80 90 91 50 40\n"
                       "3 SIMPLE_RADIAL 100 80 90 50 40 0.01\n4 RADIAL 100 80 90 50 40 0.01 0.002\n");
  Write("images.txt", "1 1 0 0 0 0 0 0 1 a.png\n\n2 1 0 0 0 0.1 0 0 2 b.png\n\n"
                      "3 1 0 0 0 0.2 0 0 3 c.png\n\n4 1 0 0 0 0.3 0 0 4 d.png\n\n");
  const Rig rig = ImportColmap(dir_, "simple");
  ASSERT_EQ(rig.cameras.size(), 4u);
  EXPECT_DOUBLE_EQ(rig.cameras[1].K(1, 1), 91.0);
  EXPECT_DOUBLE_EQ(rig.cameras[0].K(1, 1), 90.0);
  EXPECT_DOUBLE_EQ(rig.cameras[3].distortion[1], 0.002);
  EXPECT_NEAR(rig.cameras[2].Centre().x(), -0.2, 1e-12);
}

TEST_F(CalibrationImport, ColmapGarbageNamesFileLineAndField) {
  const std::string good_images = "1 1 0 0 0 0 0 0 1 a.png\n\n";
  struct Case {
    std::string cameras, images, expected;
  };
  const std::vector<Case> cases = {
      {"1 THIN_PRISM_FISHEYE 100 80 1 2 3 4 5 6 7 8 9 10 11 12\n", good_images, "THIN_PRISM_FISHEYE"},
      {"1 PINHOLE 100 80 90 50 40\n", good_images, "takes 4 parameters"},
      {"1 PINHOLE 100 eighty 90 90 50 40\n", good_images, "cameras.txt:1"},
      {"# c\n1 PINHOLE 100 80 90 90 50 nan\n", good_images, "cameras.txt:2"},
      {"1 PINHOLE 100 80\n", good_images, "expected CAMERA_ID"},
      {"1 PINHOLE 100 80 90 90 50 40\n1 PINHOLE 100 80 90 90 50 40\n", good_images, "appears twice"},
      {"1 PINHOLE 100 80 90 90 50 40\n", "1 1 0 0 0 0 0 0 7 a.png\n\n", "camera id 7"},
      {"1 PINHOLE 100 80 90 90 50 40\n", "1 1 0 0\n", "images.txt:1"},
      {"1 PINHOLE 100 80 90 90 50 40\n", "1 2 0 0 0 0 0 0 1 a.png\n", "unit length"},
      {"1 PINHOLE 100 80 90 90 50 40\n", "# only comments\n", "no images"},
      {"1 PINHOLE -100 80 90 90 50 40\n", good_images, "positive"},
      {std::string("\x7f\x45\x4c\x46\x01\x02", 6), good_images, "cameras.txt:1"},
  };
  for (const Case& c : cases) {
    Write("cameras.txt", c.cameras);
    Write("images.txt", c.images);
    EXPECT_THAT(testing::InputErrorMessage([&] { ImportColmap(dir_, "bad"); }), HasSubstr(c.expected)) << c.cameras << c.images;
  }
  Write("cameras.txt", "1 PINHOLE 100 80 90 90 50 40\n");
  std::filesystem::remove(dir_ / "images.txt");
  EXPECT_THAT(testing::InputErrorMessage([&] { ImportColmap(dir_, "bad"); }), HasSubstr("images.txt"));
}

TEST_F(CalibrationImport, OpenCvGarbageNamesFileAndField) {
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {"%YAML:1.0\nimage_width: 640\n", "missing field"},
      {"%YAML:1.0\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
       "   rows: 2\n   cols: 2\n   dt: d\n   data: [1, 0, 0, 1]\n",
       "camera_matrix: expected 3×3"},
      {"%YAML:1.0\nimage_width: wide\nimage_height: 480\ncamera_matrix: 1\n", "integers"},
      {"this is : : not [ yaml", "not a readable OpenCV FileStorage"},
      {std::string("\x00\x01\x02garbage", 10), "byte 0 is 0x00"},
      {"%YAML:1.0\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
       "   rows: 3\n   cols: 3\n   dt: d\n   data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\n"
       "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 3\n   dt: d\n"
       "   data: [0.1, 0.2, 0.3]\n",
       "distortion_coefficients: expected 4, 5 or 8"},
      {"%YAML:1.0\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
       "   rows: 3\n   cols: 3\n   dt: d\n   data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\n"
       "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [2, 0, 0, 0, 1, 0, 0, 0, 1]\n",
       "R: expected a rotation"},
  };
  for (const Case& c : cases) {
    Write("bad.yml", c.text);
    const std::string error = testing::InputErrorMessage([&] { ImportOpenCvCalibration({dir_ / "bad.yml"}, "bad"); });
    EXPECT_THAT(error, HasSubstr(c.expected)) << c.text;
    EXPECT_THAT(error, HasSubstr("bad.yml")) << c.text;
  }
  EXPECT_THAT(testing::InputErrorMessage([&] { ImportOpenCvCalibration({dir_ / "missing.yml"}, "bad"); }),
              HasSubstr("missing.yml"));
}

}  // namespace
}  // namespace lfd

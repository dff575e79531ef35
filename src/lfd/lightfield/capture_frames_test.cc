#include "lfd/lightfield/capture_frames.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/emulate/video_writer.h"
#include "lfd/util/file_io.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

class VideoCapture : public testing::TempDirTest {
 protected:
  static constexpr int kFrames = 4;

  // A moving test pattern, different per camera.
  static cv::Mat Pattern(int camera, int frame) {
    cv::Mat image(48, 64, CV_8UC3, cv::Scalar(40, 80, 120));
    cv::rectangle(image, cv::Rect(4 + 8 * frame, 10 + 4 * camera, 16, 16), cv::Scalar(250, 200, 30), cv::FILLED);
    return image;
  }

  void SetUp() override {
    testing::TempDirTest::SetUp();
    LinearRigOptions o;
    o.count = 3;
    o.width = 64;
    o.height = 48;
    rig_ = MakeLinearRig("small", o);
    WriteRigFile(rig_, dir_ / "rig.json");
    WriteCaptureJson("videos/{camera}.avi");
    std::filesystem::create_directories(dir_ / "videos");
    for (int c = 0; c < 3; ++c) {
      cv::VideoWriter writer((dir_ / "videos" / (rig_.cameras[c].name + ".avi")).string(), cv::CAP_FFMPEG,
                             cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, cv::Size(64, 48));
      ASSERT_TRUE(writer.isOpened());
      for (int f = 0; f < kFrames; ++f) writer.write(Pattern(c, f));
    }
  }

  void WriteCaptureJson(const std::string& video) {
    WriteFileAtomic(dir_ / "capture.json", R"({"format": "lfd-capture", "version": 1, "frames": 4, "rig": "rig.json",
      "video": ")" + video + "\"}");
  }

  Rig rig_;
};

TEST_F(VideoCapture, FramesReadInOrderOrBySeekingMatchWhatWasRecorded) {
  const CaptureFolder capture = OpenCapture(dir_);
  EXPECT_EQ(capture.video_pattern, "videos/{camera}.avi");
  CaptureFrameReader reader(capture);
  for (int f : {0, 1, 3, 2}) {  // in order, then skipping ahead and back
    const std::vector<cv::Mat> frame = reader.Read(f);
    ASSERT_EQ(frame.size(), 3u);
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(frame[c].size(), cv::Size(64, 48));
      // Motion JPEG is lossy (about 2 levels per channel here); a neighbouring frame is
      // off by far more (the square moved 8 pixels).
      EXPECT_LT(cv::norm(frame[c], Pattern(c, f), cv::NORM_L1) / frame[c].total(), 12.0) << "camera " << c << " frame " << f;
      EXPECT_GT(cv::norm(frame[c], Pattern(c, (f + 1) % kFrames), cv::NORM_L1) / frame[c].total(), 20.0);
    }
  }
  const std::vector<cv::Mat> one = ReadCaptureFrame(capture, 2);
  EXPECT_LT(cv::norm(one[1], Pattern(1, 2), cv::NORM_L1) / one[1].total(), 12.0);
  EXPECT_THAT(testing::InputErrorMessage([&] { reader.Read(4); }), HasSubstr("out of range"));
}

TEST_F(VideoCapture, MissingTruncatedOrMisnamedVideosAreNamed) {
  WriteCaptureJson("videos/all.avi");
  EXPECT_THAT(testing::InputErrorMessage([&] { OpenCapture(dir_); }), HasSubstr("{camera}"));
  WriteCaptureJson("videos/{camera}.avi");

  const std::filesystem::path second = dir_ / "videos" / (rig_.cameras[1].name + ".avi");
  const std::filesystem::path kept = dir_ / "kept.avi";
  std::filesystem::rename(second, kept);
  EXPECT_THAT(testing::InputErrorMessage([&] { OpenCapture(dir_); }),
              HasSubstr(rig_.cameras[1].name + ".avi: missing"));

  // Cut to a third: whatever the container still says, the file is named (at open, or at
  // the first frame it cannot decode).
  std::filesystem::copy_file(kept, second);
  std::filesystem::resize_file(second, std::filesystem::file_size(kept) / 3);
  const std::string message = testing::InputErrorMessage([&] {
    const CaptureFolder capture = OpenCapture(dir_);
    CaptureFrameReader reader(capture);
    for (int f = 0; f < kFrames; ++f) reader.Read(f);
  });
  EXPECT_THAT(message, HasSubstr(rig_.cameras[1].name + ".avi"));

  std::filesystem::remove(second);
  WriteFileAtomic(second, "not a video at all");
  EXPECT_THAT(testing::InputErrorMessage([&] { OpenCapture(dir_); }), HasSubstr(rig_.cameras[1].name + ".avi"));
}

// A long-GOP H.264 capture (P frames between I frames every 12): reading frames out of order
// must give exactly what decoding the videos from the start gives, not the nearest key frame.
TEST_F(VideoCapture, SeekingInLongGopH264GivesTheFramesADecoderGivesInOrder) {
  constexpr int kLong = 30;
  for (int c = 0; c < 3; ++c) {
    std::vector<cv::Mat> frames;
    for (int f = 0; f < kLong; ++f) {
      cv::Mat image(48, 64, CV_8UC3, cv::Scalar(40, 80, 120));
      cv::rectangle(image, cv::Rect(f % 48, 10 + 4 * c, 16, 16), cv::Scalar(250, 200 - 5 * f, 30), cv::FILLED);
      cv::putText(image, std::to_string(f), cv::Point(2, 44), cv::FONT_HERSHEY_PLAIN, 1.0, cv::Scalar(255, 255, 255));
      frames.push_back(image);
    }
    WriteMp4(dir_ / "videos" / (rig_.cameras[c].name + ".mp4"), frames, 25.0);
  }
  WriteFileAtomic(dir_ / "capture.json", R"({"format": "lfd-capture", "version": 1, "frames": 30, "rig": "rig.json",
      "video": "videos/{camera}.mp4"})");
  const CaptureFolder capture = OpenCapture(dir_);
  std::vector<std::vector<cv::Mat>> in_order;
  {
    CaptureFrameReader reader(capture);
    for (int f = 0; f < kLong; ++f) in_order.push_back(reader.Read(f));
  }
  CaptureFrameReader reader(capture);
  for (int f : {17, 5, 29, 13, 14, 2, 26, 0, 11}) {
    const std::vector<cv::Mat> frame = reader.Read(f);
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(cv::norm(frame[c], in_order[f][c], cv::NORM_INF), 0.0) << "camera " << c << " frame " << f;
    }
  }
}

}  // namespace
}  // namespace lfd

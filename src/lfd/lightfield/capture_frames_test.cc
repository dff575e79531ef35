#include "lfd/lightfield/capture_frames.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include <opencv2/imgproc.hpp>
#include <sys/stat.h>

#include <opencv2/videoio.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/emulate/video_writer.h"
#include "lfd/util/output_files.h"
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

  // A FIFO would block FFmpeg's open for ever, a device never end (issue 26 item 6).
  std::filesystem::remove(second);
  ASSERT_EQ(mkfifo(second.c_str(), 0600), 0);
  EXPECT_THAT(testing::InputErrorMessage([&] { OpenCapture(dir_); }), HasSubstr(rig_.cameras[1].name + ".avi: is a FIFO"));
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

// Every path a capture.json names resolves inside the capture's folder — after "..", an
// absolute path, a camera name in a pattern or a link — or the capture is refused naming
// capture.json, the field and that it escapes (the viewer's work folder takes captures from
// its users: "rig": "/etc/passwd" must not be read).
class CapturePaths : public testing::TempDirTest {
 protected:
  void SetUp() override {
    testing::TempDirTest::SetUp();
    LinearRigOptions o;
    o.count = 2;
    o.width = 8;
    o.height = 6;
    rig_ = MakeLinearRig("small", o);
    cap_ = dir_ / "cap";
    outside_ = dir_ / "outside";
    std::filesystem::create_directories(cap_);
    std::filesystem::create_directories(outside_);
    WriteRigFile(rig_, cap_ / "rig.json");
    WriteRigFile(rig_, outside_ / "rig.json");  // a valid rig: only where it lies is wrong
    for (int f = 0; f < 2; ++f) {
      std::filesystem::create_directories(cap_ / fmt::format("frames/{:06d}", f));
      std::filesystem::create_directories(outside_ / fmt::format("frames/{:06d}", f));
      for (const Camera& cam : rig_.cameras) {
        const cv::Mat image(6, 8, CV_8UC3, cv::Scalar(10, 20, 30 + f));
        cv::imwrite((cap_ / fmt::format("frames/{:06d}/{}.png", f, cam.name)).string(), image);
        cv::imwrite((outside_ / fmt::format("frames/{:06d}/{}.png", f, cam.name)).string(), image);
      }
    }
  }
  void Write(const std::string& fields) {
    WriteFileAtomic(cap_ / "capture.json", R"({"format": "lfd-capture", "version": 1, "frames": 2)" + fields + "}");
  }
  std::string Refusal() {
    return testing::InputErrorMessage([&] { ReadCaptureFrame(OpenCapture(cap_), 1); });
  }

  Rig rig_;
  std::filesystem::path cap_, outside_;
};

TEST_F(CapturePaths, EveryNamedPathMustLieInsideTheCaptureFolder) {
  Write("");
  EXPECT_EQ(ReadCaptureFrame(OpenCapture(cap_), 1).size(), 2u);  // the layout itself is readable
  std::filesystem::create_directory_symlink(outside_, cap_ / "elsewhere");
  std::filesystem::create_symlink(outside_ / "rig.json", cap_ / "linked_rig.json");
  const std::string out = outside_.string();
  for (const auto& [fields, field] : std::vector<std::pair<std::string, std::string>>{
           {R"(, "rig": "/etc/passwd")", "rig"},
           {R"(, "rig": "../outside/rig.json")", "rig"},
           {R"(, "rig": ")" + out + R"(/rig.json")", "rig"},
           {R"(, "rig": "linked_rig.json")", "rig"},
           {R"(, "rig": "elsewhere/rig.json")", "rig"},
           {R"(, "rig": "frames/../../outside/rig.json")", "rig"},
           {R"(, "colour": "../../../cap/frames/{frame:06d}/{camera}.png")", "colour"},
           {R"(, "colour": "../outside/frames/{frame:06d}/{camera}.png")", "colour"},
           {R"(, "colour": ")" + out + R"(/frames/{frame:06d}/{camera}.png")", "colour"},
           {R"(, "colour": "elsewhere/frames/{frame:06d}/{camera}.png")", "colour"},
           {R"(, "depth": "../outside/{frame:06d}/{camera}.pfm")", "depth"},
           {R"(, "video": "../outside/{camera}.mp4")", "video"},
           {R"(, "video": "/dev/{camera}")", "video"}}) {
    Write(fields);
    const std::string message = Refusal();
    EXPECT_THAT(message, HasSubstr((cap_ / "capture.json").string())) << fields;
    EXPECT_THAT(message, HasSubstr(": " + field + ": ")) << fields << ": " << message;
    EXPECT_THAT(message, HasSubstr("lies outside the capture folder")) << fields << ": " << message;
  }
}

// One frame's image is a link out of the folder: refused when that frame is read.
TEST_F(CapturePaths, AFramesLinkOutOfTheFolderIsRefusedWhenItIsRead) {
  Write("");
  const std::filesystem::path image = cap_ / "frames/000001" / (rig_.cameras[0].name + ".png");
  std::filesystem::remove(image);
  std::filesystem::create_symlink(outside_ / "frames/000001" / (rig_.cameras[0].name + ".png"), image);
  const CaptureFolder capture = OpenCapture(cap_);
  EXPECT_EQ(ReadCaptureFrame(capture, 0).size(), 2u);
  const std::string message = testing::InputErrorMessage([&] { ReadCaptureFrame(capture, 1); });
  EXPECT_THAT(message, HasSubstr("colour: ")) << message;
  EXPECT_THAT(message, HasSubstr("lies outside the capture folder")) << message;
}

TEST_F(CapturePaths, PathsThatStayInsideAreReadHoweverTheyAreSpelled) {
  std::filesystem::create_directories(cap_ / "rigs");
  WriteRigFile(rig_, cap_ / "rigs" / "mine.json");
  Write(R"(, "rig": "frames/../rigs/./mine.json", "colour": "./frames/{frame:06d}/../{frame:06d}/{camera}.png")");
  EXPECT_EQ(ReadCaptureFrame(OpenCapture(cap_), 1).size(), 2u);
  // The folder reached through a link, or named with a trailing slash, relative to the
  // working folder: its files are inside it all the same.
  std::filesystem::create_directory_symlink(cap_, dir_ / "via_link");
  EXPECT_EQ(ReadCaptureFrame(OpenCapture(dir_ / "via_link"), 1).size(), 2u);
  EXPECT_EQ(ReadCaptureFrame(OpenCapture(cap_.string() + "/"), 0).size(), 2u);
  // A link inside the folder to a file inside it.
  std::filesystem::create_symlink(cap_ / "rigs" / "mine.json", cap_ / "rig_link.json");
  Write(R"(, "rig": "rig_link.json")");
  EXPECT_EQ(OpenCapture(cap_).rig.cameras.size(), 2u);
}

}  // namespace
}  // namespace lfd

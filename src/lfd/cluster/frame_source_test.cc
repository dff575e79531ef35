#include "lfd/cluster/frame_source.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>

#include <opencv2/videoio.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/util/error.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

class LiveCameras : public testing::TempDirTest {
 protected:
  // A video file per camera stands in for the devices: VideoCapture opens both the same way.
  std::vector<std::string> WriteVideos(int cameras, int frames, cv::Size size) {
    std::vector<std::string> files;
    for (int c = 0; c < cameras; ++c) {
      const std::string f = (dir_ / ("cam" + std::to_string(c) + ".avi")).string();
      cv::VideoWriter w(f, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, size);
      EXPECT_TRUE(w.isOpened());
      for (int i = 0; i < frames; ++i) w.write(cv::Mat(size, CV_8UC3, cv::Scalar::all(20 * c + 40 * i)));
      files.push_back(f);
    }
    return files;
  }
  Rig rig = RigFromJson(JsonValue::Parse(R"({"name": "three", "generate": {"layout": "linear", "count": 3,
      "baseline": 0.3, "distance": 1.0, "resolution": [64, 48], "fov_deg": 50}})", "rig.json"));
};

TEST_F(LiveCameras, EveryCameraIsGrabbedThenRetrievedFrameByFrame) {
  LiveCameraSource source(rig, WriteVideos(3, 4, {64, 48}));
  EXPECT_EQ(source.frames(), 0);  // live: endless
  for (int i = 0; i < 4; ++i) {
    const std::vector<cv::Mat> cams = source.Read(i);
    ASSERT_EQ(cams.size(), 3u);
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(cams[static_cast<size_t>(c)].size(), cv::Size(64, 48));
      EXPECT_NEAR(cv::mean(cams[static_cast<size_t>(c)])[0], 20 * c + 40 * i, 4.0) << "camera " << c << " frame " << i;
    }
  }
  try {
    source.Read(4);
    FAIL() << "read past the end";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no frame to grab"), std::string::npos) << e.what();
  }
}

TEST_F(LiveCameras, BadDevicesAreNamed) {
  EXPECT_THROW(LiveCameraSource(rig, WriteVideos(2, 2, {64, 48})), InputError);  // 2 devices, 3 cameras
  try {
    LiveCameraSource(rig, {"/dev/no-such-camera0", "/dev/no-such-camera1", "/dev/no-such-camera2"});
    FAIL() << "opened nothing";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/no-such-camera0"), std::string::npos) << e.what();
  }
  // A file that is not a regular one: a FIFO would block FFmpeg's open for ever.
  std::vector<std::string> with_fifo = WriteVideos(3, 2, {64, 48});
  std::filesystem::remove(with_fifo[1]);
  ASSERT_EQ(mkfifo(with_fifo[1].c_str(), 0600), 0);
  try {
    LiveCameraSource(rig, with_fifo);
    FAIL() << "opened a FIFO";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a FIFO"), std::string::npos) << e.what();
  }
  std::filesystem::remove(with_fifo[1]);  // the videos below are written at the same names
  LiveCameraSource wrong_size(rig, WriteVideos(3, 2, {80, 48}));
  try {
    wrong_size.Read(0);
    FAIL() << "a frame of the wrong size";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("80×48"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lfd

#include "lfd/lightfield/capture_frames.h"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/display/placement.h"
#include "lfd/geometry/transform_json.h"
#include "lfd/util/error.h"
#include "lfd/util/file_io.h"
#include "lfd/util/image_io.h"
#include "lfd/util/json.h"

namespace lfd {

namespace {

// The colour-image pattern capture.json "colour" names: {camera} and {frame} or {frame:06d}.
constexpr const char* kDefaultColourPattern = "frames/{frame:06d}/{camera}.png";

std::string ExpandPattern(std::string pattern, const std::string& camera, int frame) {
  for (size_t at; (at = pattern.find("{camera}")) != std::string::npos;) pattern.replace(at, 8, camera);
  for (size_t at; (at = pattern.find("{frame:06d}")) != std::string::npos;) {
    pattern.replace(at, 11, fmt::format("{:06d}", frame));
  }
  for (size_t at; (at = pattern.find("{frame}")) != std::string::npos;) pattern.replace(at, 7, std::to_string(frame));
  return pattern;
}

// `name` — what capture.json's `field` names, expanded for `camera` when it is a pattern —
// within the capture's folder: after "..", an absolute path or a link (ResolveInsideFolder
// compares canonical paths). Else whoever can place a capture.json (the viewer's work folder
// takes captures from its users) makes lfd read any file it can. Returned as spelled, so that
// later messages name the file as the capture does.
std::filesystem::path InsideCapture(const std::filesystem::path& folder, const std::string& name, const char* field,
                                    const std::string& camera = "") {
  ResolveInsideFolder(folder, name,
                      fmt::format("{}: {}{}", (folder / "capture.json").string(), field,
                                  camera.empty() ? "" : ": camera \"" + camera + "\""),
                      "the capture folder");
  return folder / name;
}

}  // namespace

CaptureFolder OpenCapture(const std::filesystem::path& folder) {
  return CaptureFromJson(JsonValue::Load(folder / "capture.json"), folder);
}

CaptureFolder CaptureFromJson(const JsonValue& j, const std::filesystem::path& folder) {
  CaptureFolder c;
  c.folder = folder;
  // Every key lfd writes, and no other: a typo ("vidoe") must not silently mean image frames.
  j.ExpectOnlyKeys({"format", "version", "scene", "frames", "cameras", "rig", "colour", "depth", "depth_unit",
                    "video", "placement", "pixel_samples"});
  if (!j.Has("format") || j.Get("format").AsString() != "lfd-capture") {
    j.FailMessage("not an lfd capture (expected \"format\": \"lfd-capture\")");
  }
  if (j.Get("version").AsInt() != 1) j.Get("version").Fail("version 1");
  c.frames = j.Get("frames").AsPositiveInt();
  if (c.frames > 10000000) j.Get("frames").Fail("at most 10000000 frames");
  c.rig = LoadRigFile(InsideCapture(folder, j.Has("rig") ? j.Get("rig").AsString() : "rig.json", "rig"));
  if (j.Has("cameras")) {
    // The list is informative, but when present it must be the rig's cameras in rig order.
    const JsonValue names = j.Get("cameras");
    if (names.Size() != c.rig.cameras.size()) {
      names.Fail(fmt::format("the rig's {} camera names", c.rig.cameras.size()));
    }
    for (size_t i = 0; i < names.Size(); ++i) {
      if (names.At(i).AsString() != c.rig.cameras[i].name) names.At(i).Fail("\"" + c.rig.cameras[i].name + "\" (the rig's camera)");
    }
  }
  for (const char* key : {"scene", "depth", "depth_unit"}) {
    if (j.Has(key)) j.Get(key).AsString();
  }
  if (j.Has("depth")) {  // informative (lfd reads no depth from captures), but a path all the same
    for (const Camera& cam : c.rig.cameras) InsideCapture(folder, ExpandPattern(j.Get("depth").AsString(), cam.name, 0), "depth", cam.name);
  }
  if (j.Has("pixel_samples")) j.Get("pixel_samples").AsPositiveInt();  // informative: rays a pixel averages
  c.colour_pattern = kDefaultColourPattern;
  if (j.Has("colour")) {
    const JsonValue colour = j.Get("colour");
    c.colour_pattern = colour.AsString();
    if (c.colour_pattern.find("{camera}") == std::string::npos ||
        (c.colour_pattern.find("{frame}") == std::string::npos &&
         c.colour_pattern.find("{frame:06d}") == std::string::npos)) {
      colour.Fail("a path pattern holding {camera} and {frame} or {frame:06d}, e.g. \"frames/{frame:06d}/{camera}.png\"");
    }
  }
  // Every camera's first image now (a camera's name is part of its path), every frame's as it
  // is read (a frame's file may be a link).
  for (const Camera& cam : c.rig.cameras) CaptureColourFile(c, cam.name, 0);
  if (j.Has("video")) {
    c.video_pattern = j.Get("video").AsString();
    if (c.video_pattern.find("{camera}") == std::string::npos) {
      j.Get("video").Fail("a path pattern holding {camera}, e.g. \"videos/{camera}.mp4\"");
    }
    for (const Camera& cam : c.rig.cameras) {
      const std::filesystem::path file = CaptureVideoFile(c, cam.name);
      cv::VideoCapture video;
      LFD_REQUIRE(std::filesystem::exists(file), "{}: missing (capture.json \"video\" names one per camera)",
                  file.string());
      // A regular file (a FIFO would block FFmpeg, a device never end); streamed a frame at a
      // time, each frame's size checked against its camera's, at most capture.json's frames.
      RequireRegularFile(file, kVideoFileBound);
      LFD_REQUIRE(video.open(file.string(), cv::CAP_FFMPEG), "{}: not a readable video", file.string());
      const double count = video.get(cv::CAP_PROP_FRAME_COUNT);
      LFD_REQUIRE(count <= 0 || count >= c.frames, "{}: holds {:.0f} frames, capture.json says {}", file.string(),
                  count, c.frames);
    }
  }
  if (j.Has("placement")) {
    const JsonValue p = j.Get("placement");
    p.ExpectOnlyKeys({"behind_screen_fraction", "pitch_deg", "display_from_world"});
    if (p.Has("behind_screen_fraction")) {
      c.behind_screen_fraction = p.Get("behind_screen_fraction").AsDouble();
      if (std::abs(c.behind_screen_fraction) > 1) p.Get("behind_screen_fraction").Fail("a fraction within ±1");
    }
    if (p.Has("pitch_deg")) {
      c.pitch_deg = p.Get("pitch_deg").AsDouble();
      if (std::abs(c.pitch_deg) > 60) p.Get("pitch_deg").Fail("an angle within ±60°");
    }
    if (p.Has("display_from_world")) c.display_from_world = Sim3FromJson(p.Get("display_from_world"));
  }
  return c;
}

std::filesystem::path CaptureColourFile(const CaptureFolder& capture, const std::string& camera, int frame) {
  return InsideCapture(capture.folder, ExpandPattern(capture.colour_pattern, camera, frame), "colour", camera);
}

Sim3d CaptureDisplayFromWorld(const CaptureFolder& capture, const Display& display) {
  if (capture.display_from_world) return *capture.display_from_world;
  LFD_REQUIRE(capture.rig.roi.has_value(),
              "{}: the rig has no \"roi\" (region of interest): add one to place the scene in the display",
              (capture.folder / "rig.json").string());
  return DisplayFromWorld(*capture.rig.roi, display, capture.behind_screen_fraction, capture.pitch_deg);
}

std::filesystem::path CaptureVideoFile(const CaptureFolder& capture, const std::string& camera) {
  std::string name = capture.video_pattern;
  name.replace(name.find("{camera}"), 8, camera);
  return InsideCapture(capture.folder, name, "video", camera);
}

namespace {

void CheckFrameSize(const cv::Mat& image, const Camera& cam, const std::string& source) {
  LFD_REQUIRE(image.cols == cam.width && image.rows == cam.height, "{}: image is {}×{}, expected camera {}'s {}×{}",
              source, image.cols, image.rows, cam.name, cam.width, cam.height);
}

}  // namespace

struct CaptureFrameReader::Videos {
  std::vector<cv::VideoCapture> videos;
  int next = 0;  // the frame every video reads next
};

CaptureFrameReader::CaptureFrameReader(const CaptureFolder& capture) : capture_(capture) {
  if (capture.video_pattern.empty()) return;
  videos_ = std::make_unique<Videos>();
  for (const Camera& cam : capture.rig.cameras) {
    const std::filesystem::path file = CaptureVideoFile(capture, cam.name);
    videos_->videos.emplace_back();
    LFD_REQUIRE(videos_->videos.back().open(file.string(), cv::CAP_FFMPEG), "{}: not a readable video",
                file.string());
  }
}

CaptureFrameReader::~CaptureFrameReader() = default;

std::vector<cv::Mat> CaptureFrameReader::Read(int frame) {
  LFD_REQUIRE(frame >= 0 && frame < capture_.frames, "{}: frame {} out of range (the capture has {} frames)",
              capture_.folder.string(), frame, capture_.frames);
  std::vector<cv::Mat> images;
  const std::vector<Camera>& cameras = capture_.rig.cameras;
  for (size_t i = 0; i < cameras.size(); ++i) {
    const Camera& cam = cameras[i];
    if (!videos_) {
      const auto file = CaptureColourFile(capture_, cam.name, frame);
      images.push_back(ReadImage(file, cv::IMREAD_COLOR));
      CheckFrameSize(images.back(), cam, file.string());
      continue;
    }
    cv::VideoCapture& video = videos_->videos[i];
    if (frame != videos_->next) video.set(cv::CAP_PROP_POS_FRAMES, frame);
    cv::Mat image;
    const std::string file = CaptureVideoFile(capture_, cam.name).string();
    LFD_REQUIRE(video.read(image) && !image.empty(),
                "{}: cannot decode frame {} (the video is cut short or damaged; capture.json says {} frames)", file,
                frame, capture_.frames);
    CheckFrameSize(image, cam, fmt::format("{} frame {}", file, frame));
    images.push_back(std::move(image));
  }
  if (videos_) videos_->next = frame + 1;
  return images;
}

std::vector<cv::Mat> ReadCaptureFrame(const CaptureFolder& capture, int frame) {
  return CaptureFrameReader(capture).Read(frame);
}

}  // namespace lfd

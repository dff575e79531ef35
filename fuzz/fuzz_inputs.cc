#include "fuzz/fuzz_inputs.h"

#include <unistd.h>

#include <filesystem>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "lfd/capture/calibration_import.h"
#include "lfd/capture/rig_json.h"
#include "lfd/cluster/frame_message.h"
#include "lfd/cluster/node_testing.h"
#include "lfd/cluster/stream_coding.h"
#include "lfd/display/display_geometry.h"
#include "lfd/display/display_json.h"
#include "lfd/calibrate/display_calibration.h"
#include "lfd/gl/gl_replay.h"
#include "lfd/gl/gl_stream.h"
#include "lfd/interact/calibration_session.h"
#include "lfd/interact/leap_calibration.h"
#include "lfd/interact/leap_recording.h"
#include "lfd/interact/map_navigation.h"
#include "lfd/interact/object_gestures.h"
#include "lfd/interact/questionnaires.h"
#include "lfd/lightfield/all_in_focus.h"
#include "lfd/lightfield/capture_frames.h"
#include "lfd/lightfield/conversion_table.h"
#include "lfd/lightfield/plain_converter.h"
#include "lfd/retarget/retarget_function.h"
#include "lfd/scene/model_loading.h"
#include "lfd/scene/scene_json.h"
#include "lfd/serve/api_error.h"
#include "lfd/serve/request_parameters.h"
#include "lfd/transmit/frame_packing.h"
#include "lfd/util/check.h"
#include "lfd/util/error.h"
#include "lfd/util/output_files.h"
#include "lfd/util/image_io.h"
#include "lfd/util/json.h"
#include "lfd/util/log.h"
#include "lfd/util/parallel.h"

namespace lfd::fuzz {
namespace {

// Inputs made of two files (COLMAP's cameras.txt and images.txt, an OBJ and its MTL) are one
// fuzz input split at the first NUL byte.
std::pair<std::string, std::string> SplitAtNul(std::string_view bytes) {
  const size_t at = bytes.find('\0');
  if (at == std::string_view::npos) return {std::string(bytes), ""};
  return {std::string(bytes.substr(0, at)), std::string(bytes.substr(at + 1))};
}

// A folder of this process with what the capture and table targets need beside their input.
const std::filesystem::path& ScratchFolder() {
  static const std::filesystem::path folder = [] {
    const auto f = std::filesystem::temp_directory_path() / ("lfd-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(f);
    // The model the scene_json seeds name.
    WriteFileAtomic(f / "box.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 2 5\n");
    return f;
  }();
  return folder;
}

// The geometry the conversion-table target reads tables for: a small display and rig, so a
// seed table is a few kilobytes (scripts/fuzz.sh writes it with --write-seed).
const char* kTableDisplay = R"({"name": "fuzz", "screen": {"width_mm": 160, "height_mm": 90},
  "modules": {"generate": {"count": 2, "resolution": [16, 9], "fov_deg": 40, "angular_resolution_deg": 2}},
  "observer": {"distance_mm": 400}})";
const char* kTableRig = R"({"name": "fuzz", "generate": {"layout": "linear", "count": 3, "baseline": 0.3,
  "distance": 1.0, "resolution": [32, 24], "fov_deg": 50}})";

struct TableSetup {
  Display display = DisplayFromJson(JsonValue::Parse(kTableDisplay, "fuzz display"));
  Rig rig = RigFromJson(JsonValue::Parse(kTableRig, "fuzz rig"));
  Sim3d display_from_world{100.0, Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, -50)};
  ConversionGeometry geometry() const { return {&display, &rig, display_from_world}; }
};

const TableSetup& Table() {
  static const TableSetup setup;
  return setup;
}

void FeedDisplay(std::string_view bytes) {
  const Display d = DisplayFromJson(JsonValue::Parse(bytes, "display.json"));
  // The geometry a valid display promises: the central pixel of every module traced.
  for (int m = 0; m < d.num_modules(); ++m) {
    const auto hit = TraceModulePixel(d, m, Eigen::Vector2d(d.module(m).width() / 2.0, d.module(m).height() / 2.0));
    if (hit) RenderingRay(d, *hit);
  }
}

void FeedRig(std::string_view bytes) { RigFromJson(JsonValue::Parse(bytes, "rig.json")); }

void FeedOpenCvCalibration(std::string_view bytes) {
  Rig rig;
  rig.cameras = CamerasFromOpenCvText(std::string(bytes), "calibration.yml", "camera");
  rig.Check("calibration.yml");
}

void FeedColmap(std::string_view bytes) {
  const auto [cameras, images] = SplitAtNul(bytes);
  ImportColmapText(cameras, "cameras.txt", images, "images.txt", "colmap");
}

void FeedScene(std::string_view bytes) {
  SceneFromJson(JsonValue::Parse(bytes, "scene.json"), ScratchFolder());
}

void FeedCapture(std::string_view bytes) {
  const std::filesystem::path folder = ScratchFolder() / "capture";
  if (!std::filesystem::exists(folder / "rig.json")) WriteRigFile(Table().rig, folder / "rig.json");
  const CaptureFolder capture = CaptureFromJson(JsonValue::Parse(bytes, "capture.json"), folder);
  CaptureColourFile(capture, capture.rig.cameras.front().name, capture.frames - 1);
}

// A query string or form body of `lfd serve` (POST /api/jobs's parameters): refused with the
// viewer's ApiError, which the server answers as a 400.
void FeedRequestParameters(std::string_view bytes) {
  static const std::vector<std::string> allowed = {"display", "scene", "capture", "rig", "method", "retarget", "pixel_samples"};
  std::map<std::string, std::string> params;
  try {
    ParseRequestParameters(bytes, allowed, "/api/jobs", &params);
  } catch (const ApiError& e) {
    throw InputError(e.message);
  }
  LFD_CHECK(params.size() <= allowed.size(), "{} parameters of {} names", params.size(), allowed.size());
}

// An output folder's marker (.lfd-output, util/output_files.h): may the folder be replaced?
void FeedOutputMarker(std::string_view bytes) {
  const std::filesystem::path folder = ScratchFolder() / "marked";
  std::filesystem::create_directories(folder / "sub");
  WriteFileAtomic(folder / "module_000.png", "png");
  WriteFileAtomic(folder / kOutputMarkerName, bytes);
  RequireReplaceableOutputFolder(folder, output_kind::kModuleImages);
}

void FeedLayout(std::string_view bytes) {
  const PackLayout layout = PackLayout::FromJson(JsonValue::Parse(bytes, "layout.json"));
  // Unpack a black frame of the layout's size when that stays small (a valid layout may
  // describe gigapixels of cameras; the fuzzer's memory is bounded).
  double pixels = 1.0 * layout.width * layout.height;
  for (const cv::Size& s : layout.cameras) pixels += 1.0 * s.width * s.height;
  if (pixels < 4e6) UnpackFrame(layout, cv::Mat(layout.height, layout.width, CV_8UC3, cv::Scalar(0, 0, 0)));
}

void FeedTable(std::string_view bytes) {
  std::istringstream in{std::string(bytes)};
  const ConversionTable table = ConversionTable::Load(in, "table.lfdct", Table().geometry());
  std::vector<cv::Mat> cameras;
  for (const Camera& c : Table().rig.cameras) cameras.emplace_back(c.height, c.width, CV_8UC3, cv::Scalar(9, 99, 199));
  for (int m = table.first_module(); m < table.last_module(); ++m) ConvertModule(table, m, cameras);
}

void FeedImage(std::string_view bytes) { DecodeImage(bytes, "image.pfm", cv::IMREAD_UNCHANGED); }

void FeedObj(std::string_view bytes) {
  const auto [obj, mtl] = SplitAtNul(bytes);
  Scene scene;
  LoadObjFromText(obj, mtl, ScratchFolder(), "model.obj", scene);
  scene.Check("model.obj");
}

// The all-in-focus options file (`lfd convert --options`), then the checks against a small module.
void FeedAllInFocusOptions(std::string_view bytes) {
  const AllInFocusOptions o = AllInFocusOptionsFromJson(JsonValue::Parse(bytes, "options.json"));
  o.sweep.CheckFor(64, 36);
}

// The retargeting options file (`--retarget-options`).
void FeedRetargetOptions(std::string_view bytes) { RetargetOptionsFromJson(JsonValue::Parse(bytes, "options.json")); }

// A retarget.json (`--retarget FILE.json`), then the function used: a display ray's preimage
// and a point mapped both ways.
void FeedRetargetJson(std::string_view bytes) {
  const DepthRetarget r = DepthRetarget::FromJson(JsonValue::Parse(bytes, "retarget.json"));
  Ray ray;
  ray.origin = r.centre() + Eigen::Vector3d(100, 0, 0);
  ray.direction = Eigen::Vector3d(-0.1, 0.02, -1).normalized();
  DepthRetarget::Preimage walk(r, ray, 0.1);
  DepthRetarget::Segment s;
  for (int i = 0; i < 10000 && walk.Next(&s); ++i) {
  }
  r.PlacedFromDisplay(r.DisplayFromPlaced(Eigen::Vector3d(10, 20, r.map().xs().front())));
}

// A frame message as a render node receives it (cluster/frame_message.h).
void FeedFrameMessage(std::string_view bytes) { DecodeFrameMessage(bytes); }

// A frame message through a node's stream decoder (cluster/stream_coding.h): the layout JSON,
// the packed layout, the parts (JPEG, PNG, raw, H.264), for a rig of three 64 × 48 cameras.
void FeedStreamMessage(std::string_view bytes) {
  static const lfd::testing::TinyNode tiny;  // the seeds were coded for its rig
  StreamDecoder decoder(tiny.rig);
  // The checksum recomputed, so that mutations reach the layout and the parts rather than stop
  // at the CRC (the frame_message target fuzzes the CRC check itself).
  std::string fixed(bytes);
  if (fixed.size() >= 4) {
    const uint32_t crc = FrameMessageChecksum(std::string_view(fixed).substr(0, fixed.size() - 4));
    for (int k = 0; k < 4; ++k) fixed[fixed.size() - 4 + static_cast<size_t>(k)] = static_cast<char>(crc >> (8 * k));
  }
  const FrameMessage m = DecodeFrameMessage(fixed);
  decoder.Decode(m);
  FrameMessage next = m;
  ++next.frame_id;
  decoder.Absorb(next);  // the same again, as the next frame of its stream
}

// A Leap service message (interact/leap_frame.h), then the same bytes as a recording file.
void FeedLeapFrame(std::string_view bytes) {
  try {
    ParseLeapMessage(bytes);
  } catch (const InputError&) {
  }
  // The recording's frames through the gestures, whatever they hold.
  const LeapRecording recording = ParseLeapRecording(bytes, "recording.json");
  ObjectGestures object(ExtentsBox{Eigen::Vector3d::Constant(-500), Eigen::Vector3d::Constant(500)});
  MapNavigator map;
  for (const LeapFrame& f : recording.frames) {
    object.Update(f);
    map.Update(f);
  }
  FindDwells(recording.frames);
}

// A recorded OpenGL command stream (gl/gl_stream.h), as the back end reads it, then its last
// frame replayed on the CPU (the fixed-function pipeline and the core state with its bytes).
void FeedGlStream(std::string_view bytes) {
  const std::vector<GlFrame> frames = ParseGlStream(bytes, "stream.lfdgl");
  if (!frames.empty()) ReplayEyeFrame(frames, frames.size() - 1);
}

// A calibration's photos.json (calibrate/display_calibration.h).
void FeedCalibrationPhotos(std::string_view bytes) { PhotoManifest::FromJson(JsonValue::Parse(std::string(bytes), "photos.json")); }

// The interaction's JSON files: a Leap calibration, then a touch-study answer file.
void FeedInteractJson(std::string_view bytes) {
  const std::string text(bytes);
  try {
    LeapCalibration::FromJson(JsonValue::Parse(text, "calibration.json"));
  } catch (const InputError&) {
  }
  ReadParticipantAnswers(JsonValue::Parse(text, "participant_01.json"));
}

void FeedGltf(std::string_view bytes) {
  Scene scene;
  const bool binary = bytes.substr(0, 4) == "glTF";
  LoadGltfFromMemory(bytes, binary, ScratchFolder(), binary ? "model.glb" : "model.gltf", scene);
  scene.Check("model.gltf");
}

}  // namespace

const std::vector<FuzzTarget>& FuzzTargets() {
  static const std::vector<FuzzTarget> targets = {
      {"display_json", "display JSON", FeedDisplay},
      {"rig_json", "rig JSON", FeedRig},
      {"opencv_calibration", "OpenCV FileStorage calibration (YAML, XML, JSON)", FeedOpenCvCalibration},
      {"colmap_text", "COLMAP cameras.txt + images.txt", FeedColmap},
      {"scene_json", "scene JSON", FeedScene},
      {"capture_json", "capture.json", FeedCapture},
      {"layout_json", "packed-frame layout.json", FeedLayout},
      {"conversion_table", "conversion-table file (.lfdct)", FeedTable},
      {"pfm_image", "PFM depth and other images (DecodeImage)", FeedImage},
      {"obj_mtl", "OBJ + MTL model", FeedObj},
      {"gltf", "glTF 2.0 / GLB model", FeedGltf},
      {"all_in_focus_options", "all-in-focus options JSON (lfd convert --options)", FeedAllInFocusOptions},
      {"retarget_options", "retargeting options JSON (--retarget-options)", FeedRetargetOptions},
      {"leap_frame", "Leap service message and Leap recording, the recording through the gestures (interact/)", FeedLeapFrame},
      {"interact_json", "Leap calibration JSON and touch-study answer file (interact/)", FeedInteractJson},
      {"gl_stream", "OpenGL command stream recorded by liblfd_glwrap.so (gl/)", FeedGlStream},
      {"calibration_photos", "display calibration photos.json (calibrate/)", FeedCalibrationPhotos},
      {"stream_message", "frame message through a node's stream decoder (cluster/stream_coding.h)", FeedStreamMessage},
      {"retarget_json", "retargeting function (--retarget FILE.json, retarget.json)", FeedRetargetJson},
      {"frame_message", "front end → render node frame message", FeedFrameMessage},
      {"output_marker", "an output folder's .lfd-output marker (util/output_files.h)", FeedOutputMarker},
      {"request_parameters", "`lfd serve` query string or form body (serve/request_parameters.h)", FeedRequestParameters},
  };
  return targets;
}

bool Feed(std::string_view name, std::string_view bytes) {
  static const bool quiet = [] {
    InitLogging(Verbosity::kQuiet);  // warnings about fuzzed files are expected, not news
    SetNumThreads(1);                // deterministic, and the fuzzer runs one input at a time
    spdlog::set_level(spdlog::level::off);
    return true;
  }();
  (void)quiet;
  for (const FuzzTarget& t : FuzzTargets()) {
    if (name != t.name) continue;
    try {
      t.feed(bytes);
      return true;
    } catch (const InputError&) {
      return false;
    }
  }
  LFD_CHECK(false, "unknown fuzz target {}", std::string(name));
  return false;
}

void WriteConversionTableSeed(const std::string& file) {
  ConversionTable::Build(Table().geometry(), 0, Table().display.num_modules()).Save(file);
}

}  // namespace lfd::fuzz

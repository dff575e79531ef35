// lfd interact play: a recording's hands acting on an interactive scene, rendered through the
// display and seen by one eye (docs/interaction.md "Rendering what the hands do").
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "lfd/cli/commands.h"
#include "lfd/display/display_json.h"
#include "lfd/emulate/video_writer.h"
#include "lfd/interact/interactive_view.h"
#include "lfd/interact/leap_recording.h"
#include "lfd/interact/touch.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/ray_tracer.h"
#include "lfd/scene/scene_json.h"
#include "lfd/util/error.h"
#include "lfd/util/output_files.h"
#include "lfd/util/image_io.h"
#include "lfd/util/json.h"
#include "lfd/util/progress.h"
#include "lfd/util/timer.h"

namespace lfd::cli {
namespace {

bool SamePlacement(const Sim3d& a, const Sim3d& b) {
  return a.scale == b.scale && a.rotation.coeffs() == b.rotation.coeffs() && a.translation == b.translation;
}

struct PlayArgs {
  std::string recording, scene = "tiles", display = "desk", eye, out, states, calibration;
  double fps = 10, seconds = 0;
  int width = 0, height = 0;
};

void RunPlay(const PlayArgs& a) {
  const bool to_video = a.out.ends_with(".mp4");
  if (!to_video) RequireReplaceableOutputFolder(a.out, output_kind::kInteraction);
  const LeapRecording recording = ReadLeapRecording(a.recording);
  LFD_REQUIRE(!recording.frames.empty(), "{}: no frames to play", a.recording);
  const Display display = LoadDisplay(a.display);
  EmulatorOptions eo;
  // One of width and height given: the other keeps the screen's aspect.
  const double aspect = display.screen_height_mm() / display.screen_width_mm();
  eo.width = a.width > 0 ? a.width : (a.height > 0 ? std::max(1, static_cast<int>(std::lround(a.height / aspect))) : 0);
  eo.height = a.height > 0 ? a.height : (a.width > 0 ? std::max(1, static_cast<int>(std::lround(a.width * aspect))) : 0);
  const Emulator emulator(display, eo);
  const Eigen::Vector3d eye = a.eye.empty() ? display.observer() : ParseEye("--eye", a.eye);
  ObjectGestureOptions go;
  go.tracking.display_from_leap = a.calibration.empty() ? DefaultDisplayFromLeap(display)
                                                        : LeapCalibration::FromJson(JsonValue::Load(a.calibration)).display_from_leap;
  const LeapCalibration leap{go.tracking.display_from_leap, {}, {}};

  // The scene: the touch study's tiles (touched by the fingertip), or a scene the gestures move.
  const bool tiles = a.scene == "tiles";
  TouchTrial trial;
  const double z = display.comfortable_front_mm() / 2;
  trial.tiles = {Eigen::Vector3d(-display.screen_width_mm() / 4, 0, z), Eigen::Vector3d(0, 0, z),
                 Eigen::Vector3d(display.screen_width_mm() / 4, 0, z)};
  trial.target = 1;
  const Scene scene = tiles ? TilesScene(trial) : LoadScene(a.scene);
  const Sim3d placed = DisplayFromWorld(scene, display);
  TouchDetector touch(display, trial.Faces());
  ObjectGestures gestures(ExtentsBox::OfDisplay(display), go);

  const double t0 = recording.frames.front().timestamp_us * 1e-6;
  const double t1 = recording.frames.back().timestamp_us * 1e-6;
  const double end = a.seconds > 0 ? std::min(t1, t0 + a.seconds) : t1;
  const int count = std::max(1, static_cast<int>(std::floor((end - t0) * a.fps)) + 1);
  std::optional<StagingFolder> folder;
  if (!to_video) folder.emplace(a.out, output_kind::kInteraction);
  std::vector<cv::Mat> frames;
  std::string states;
  ProgressReporter progress("play", count);
  size_t next = 0;
  int touches = 0;
  int64_t rays = 0;
  std::optional<int> touched_at;
  std::optional<RayTracer> tracer;
  Sim3d traced_with;
  Timer render_time;
  double rendering_s = 0;
  for (int k = 0; k < count; ++k) {
    const double t = t0 + k / a.fps;
    std::optional<Eigen::Vector3d> tip;
    std::optional<int> touched;
    while (next < recording.frames.size() && recording.frames[next].timestamp_us * 1e-6 <= t + 1e-9) {
      const LeapFrame& f = recording.frames[next++];
      gestures.Update(f);
      const std::optional<Eigen::Vector3d> leap_tip = IndexFingertip(f);
      tip = leap_tip ? std::optional<Eigen::Vector3d>(leap.Apply(*leap_tip)) : std::nullopt;
      if (tiles) {
        if (const std::optional<int> hit = touch.Update(f.timestamp_us * 1e-6, tip)) {
          touched = hit;
          ++touches;
        }
      }
    }
    if (touched) touched_at = k;
    const ObjectGestureState& s = gestures.state();
    const Sim3d display_from_world = tiles ? placed : PosedDisplayFromWorld(placed, s.pose);
    render_time.Restart();
    int64_t frame_rays = 0;
    // The scene is baked again only when the gestures moved it (never for the tiles).
    if (!tracer || !SamePlacement(display_from_world, traced_with)) {
      tracer.emplace(scene, display_from_world);
      traced_with = display_from_world;
    }
    cv::Mat view = RenderInteractiveView(*tracer, display, emulator, eye, &frame_rays);
    rendering_s += render_time.ElapsedSeconds();
    rays += frame_rays;
    const bool touching = tiles && touched_at && k - *touched_at < std::max(1, static_cast<int>(a.fps / 2));
    const std::string caption =
        tiles ? fmt::format("t {:.2f} s  touches {}", t - t0, touches) : fmt::format("t {:.2f} s  {}", t - t0, ObjectGestureName(s.mode));
    DrawOverlay(view, tip ? ViewPixelOf(display, emulator, eye, *tip) : std::nullopt, touching, caption);
    nlohmann::json line = s.ToJson();
    line["frame"] = k;
    line["t"] = t - t0;
    if (tip) line["fingertip"] = {tip->x(), tip->y(), tip->z()};
    if (tiles) line["touched"] = touched ? nlohmann::json(*touched) : nlohmann::json(nullptr);
    states += line.dump() + "\n";
    if (to_video) {
      frames.push_back(std::move(view));
    } else {
      WritePng(folder->path() / fmt::format("frame_{:04d}.png", k), view);
    }
    progress.Advance();
  }
  progress.Done();
  if (to_video) {
    WriteMp4(a.out, frames, a.fps);
  } else {
    folder->Commit();
  }
  if (!a.states.empty()) WriteFileAtomic(a.states, states);
  std::printf("%s: %d frames at %.1f frames/s from %s on %s (%s); %.0f ms and %.2f M rays a frame%s\n", a.out.c_str(), count, a.fps,
              a.recording.c_str(), display.name().c_str(), a.scene.c_str(), 1000 * rendering_s / count, rays / 1e6 / count,
              tiles ? fmt::format("; {} touches", touches).c_str() : "");
}

}  // namespace

void AddInteractPlayCommand(CLI::App& interact) {
  auto a = std::make_shared<PlayArgs>();
  CLI::App* play = interact.add_subcommand("play", "A recording's hands on an interactive scene, as one eye sees the display: frames or an mp4, and the states");
  play->add_option("RECORDING", a->recording, "A Leap recording")->required();
  play->add_option("--scene", a->scene, "tiles (the touch study's; touched by the fingertip) or a scene the gestures move (built-in name, JSON or model)")
      ->capture_default_str();
  play->add_option("--display", a->display, "Display preset or JSON file")->capture_default_str();
  play->add_option("--eye", a->eye, "Eye position x,y,z in display mm (default: the observer)");
  play->add_option("--fps", a->fps, "Frames per second of the output")->check(CLI::Range(0.1, 240.0))->capture_default_str();
  play->add_option("--seconds", a->seconds, "Play at most this much of the recording (0: all)")->check(CLI::Range(0.0, 1e6));
  play->add_option("--width", a->width, "Output width (default: the display's 2D-equivalent)")->check(CLI::Range(0, 16384));
  play->add_option("--height", a->height, "Output height")->check(CLI::Range(0, 16384));
  play->add_option("--calibration", a->calibration, "A Leap calibration (lfd-leap-calibration JSON; default: the device in front, axes parallel)");
  play->add_option("--out", a->out, "An .mp4 file or a folder of frame_NNNN.png")->required();
  play->add_option("--states", a->states, "Write the state per output frame as JSON lines (frame, t, mode, position, orientation, scale, fingertip, touched)");
  play->callback([a] {
    ScopedTimer timer("interact play");
    RunPlay(*a);
  });
}

}  // namespace lfd::cli

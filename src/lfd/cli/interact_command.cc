// lfd interact …: hands in front of the display (docs/interaction.md).
#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "lfd/cli/commands.h"
#include "lfd/display/display_json.h"
#include "lfd/interact/map_navigation.h"
#include "lfd/interact/object_gestures.h"
#include "lfd/util/output_files.h"
#include "lfd/interact/calibration_session.h"
#include "lfd/interact/gesture_cases.h"
#include "lfd/interact/leap_calibration.h"
#include "lfd/interact/leap_recording.h"

namespace lfd::cli {

void AddInteractCommands(CLI::App& app) {
  CLI::App* interact = app.add_subcommand("interact", "Hand interaction: Leap Motion frames, gestures, touch");
  interact->require_subcommand(1);
  AddInteractLiveCommands(*interact);
  AddInteractPlayCommand(*interact);
  AddInteractStudyCommand(*interact);
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* info = interact->add_subcommand("info", "What a Leap recording holds: frames, duration, rate, hands");
  info->add_option("FILE", *file, "A leapjs-playback recording, a list of frames, or an lfd recording (.jsonl)")->required();
  info->add_flag("--json", *json, "Print JSON (keys frames, duration_s, frame_rate, max_hands, max_pointables, "
                                  "frames_with_hands, format)");
  info->callback([file, json] {
    const LeapRecording r = ReadLeapRecording(*file);
    const LeapRecordingInfo i = DescribeLeapRecording(r);
    if (*json) {
      nlohmann::json j = i.ToJson();
      j["format"] = r.format;
      j["file"] = *file;
      std::printf("%s\n", j.dump(2).c_str());
      return;
    }
    std::string hands;
    for (size_t k = 0; k < i.frames_with_hands.size(); ++k) {
      if (i.frames_with_hands[k] > 0) hands += fmt::format("{}{} with {} hand{}", hands.empty() ? "" : ", ", i.frames_with_hands[k], k, k == 1 ? "" : "s");
    }
    std::printf("%s (%s): %d frames, %.2f s, %.1f frames/s; at most %d hands, %d pointables; %s\n", file->c_str(),
                r.format.c_str(), i.frames, i.duration_s, i.frame_rate, i.max_hands, i.max_pointables, hands.c_str());
  });

  // The calibration's accuracy against the samples per marker (thesis 5.4.1), simulated.
  struct StudyArgs {
    std::string display = "desk";
    int trials = 20, outliers = 1;
    double tremor_mm = 1.0, outlier_mm = 40.0;
    bool json = false;
  };
  auto a = std::make_shared<StudyArgs>();
  CLI::App* study = interact->add_subcommand(
      "calibration-study", "Leap-to-display calibration error over the volume against samples per marker (simulated)");
  study->add_option("--display", a->display, "Display preset or JSON file")->capture_default_str();
  study->add_option("--trials", a->trials, "Random sessions per row")->check(CLI::Range(1, 10000))->capture_default_str();
  study->add_option("--tremor-mm", a->tremor_mm, "Fingertip tremor, σ per axis")->check(CLI::Range(0.0, 100.0))->capture_default_str();
  study->add_option("--outliers", a->outliers, "Markers touched in the wrong place")->check(CLI::Range(0, 6))->capture_default_str();
  study->add_option("--outlier-mm", a->outlier_mm, "How far off they were touched")->check(CLI::Range(0.0, 1000.0))->capture_default_str();
  study->add_flag("--json", a->json, "Print JSON (rows: samples, mean_rms_mm, worst_rms_mm, mean_max_mm)");
  study->callback([a] {
    const InteractionVolume v = InteractionVolume::OfDisplay(LoadDisplay(a->display));
    nlohmann::json rows = nlohmann::json::array();
    if (!a->json) {
      std::printf("volume %.0f × %.0f × %.0f mm, %d trials, tremor %.1f mm, %d outlier marker(s) %.0f mm off\n",
                  v.max.x() - v.min.x(), v.max.y() - v.min.y(), v.max.z() - v.min.z(), a->trials, a->tremor_mm,
                  a->outliers, a->outlier_mm);
      std::printf("samples/marker  mean RMS  worst RMS  mean max (mm, 20×20×20 grid)\n");
    }
    for (const int samples : {1, 2, 5, 10, 20, 50, 100}) {
      double sum = 0, worst = 0, max_sum = 0;
      for (int t = 0; t < a->trials; ++t) {
        const SimulatedCalibration s =
            SimulateCalibration(v, samples, a->tremor_mm, a->outliers, a->outlier_mm, static_cast<uint64_t>(t + 1));
        sum += s.error.rms_mm;
        worst = std::max(worst, s.error.rms_mm);
        max_sum += s.error.max_mm;
      }
      const double n = a->trials;
      rows.push_back({{"samples", samples}, {"mean_rms_mm", sum / n}, {"worst_rms_mm", worst}, {"mean_max_mm", max_sum / n}});
      if (!a->json) std::printf("%14d  %8.3f  %9.3f  %8.3f\n", samples, sum / n, worst, max_sum / n);
    }
    if (a->json) std::printf("%s\n", nlohmann::json{{"display", a->display}, {"rows", rows}}.dump(2).c_str());
  });
  // The calibration from a recorded session of the ten markers' dwells (thesis 5.4.1).
  struct CalibrateArgs {
    std::string recording, display = "desk", out, simulate;
    uint64_t seed = 1;
    double dwell_s = 1.5;
    bool json = false;
  };
  auto c = std::make_shared<CalibrateArgs>();
  CLI::App* calibrate = interact->add_subcommand(
      "calibrate", "Fit the Leap-to-display calibration from a recording of the ten markers touched in order (or simulate one)");
  calibrate->add_option("RECORDING", c->recording, "A Leap recording of the session (with --simulate: written)")->required();
  calibrate->add_option("--display", c->display, "Display preset or JSON file (its interaction volume gives the markers)")->capture_default_str();
  calibrate->add_option("--out", c->out, "Write the calibration here (lfd-leap-calibration JSON)");
  calibrate->add_flag("--simulate", [c](int64_t) { c->simulate = "yes"; },
                      "Write a simulated session (a random placement, 1 mm tremor, false positions) to RECORDING first");
  calibrate->add_option("--seed", c->seed, "With --simulate: the placement's and noise's seed")->capture_default_str();
  calibrate->add_option("--dwell-s", c->dwell_s, "With --simulate: how long each marker is held")->check(CLI::Range(0.7, 60.0))->capture_default_str();
  calibrate->add_flag("--json", c->json, "Print JSON (the calibration, and with --simulate its error over the volume)");
  calibrate->callback([c] {
    const Display d = LoadDisplay(c->display);
    const InteractionVolume v = InteractionVolume::OfDisplay(d);
    std::optional<Affine34> truth;
    if (!c->simulate.empty()) {
      // RECORDING is written here: an output, kept apart from the display file it is made for.
      RequireOutputApartFromInputs({"RECORDING", c->recording}, {{"--display", c->display}});
      truth = SimulateCalibration(v, 1, 0.0, 0, 0.0, c->seed).truth;
      SyntheticHandOptions hands;
      hands.tremor_mm = 1.0;
      hands.false_positions_per_s = 1.0;
      hands.dropouts_per_s = 0.3;
      hands.seed = c->seed;
      WriteLeapRecording(c->recording, SimulateCalibrationSession(v, *truth, c->dwell_s, hands));
    }
    const LeapCalibration fitted = CalibrateFromRecording(ReadLeapRecording(c->recording).frames, v);
    nlohmann::json j = fitted.ToJson();
    if (!c->out.empty()) WriteJsonFile(c->out, j);
    double worst = 0;
    int inliers = 0;
    for (size_t k = 0; k < fitted.residuals_mm.size(); ++k) {
      if (fitted.inliers[k]) {
        ++inliers;
        worst = std::max(worst, fitted.residuals_mm[k]);
      }
    }
    std::optional<VolumeError> error;
    if (truth) error = CompareOverVolume(fitted.display_from_leap, *truth, v);
    if (c->json) {
      if (error) j["error_over_volume"] = {{"rms_mm", error->rms_mm}, {"max_mm", error->max_mm}};
      std::printf("%s\n", j.dump(2).c_str());
      return;
    }
    std::printf("%s: %d of 10 markers inliers, worst residual %.2f mm%s%s\n", c->recording.c_str(), inliers, worst,
                error ? fmt::format("; against the simulated truth {:.3f} mm RMS, {:.3f} mm max over the volume", error->rms_mm, error->max_mm).c_str() : "",
                c->out.empty() ? "" : ("; wrote " + c->out).c_str());
  });

  // The gestures on scripted hands with the device's noise (thesis 5.3, 8.2).
  struct GestureStudyArgs {
    int seeds = 20;
    bool json = false;
  };
  auto g = std::make_shared<GestureStudyArgs>();
  CLI::App* gesture_study = interact->add_subcommand(
      "gesture-study", "Every HoloLeap and map gesture, scripted with tremor, dropouts, freezes and false positions: how well it is recognised");
  gesture_study->add_option("--seeds", g->seeds, "Noise seeds per gesture")->check(CLI::Range(1, 10000))->capture_default_str();
  gesture_study->add_flag("--json", g->json, "Print JSON (rows: gesture, frames, worst_fraction, mean_fraction, worst_reported_fraction, worst_recognised_s, spurious_switches)");
  gesture_study->callback([g] {
    std::vector<GestureCase> cases = ObjectGestureCases();
    for (GestureCase& c : MapGestureCases()) cases.push_back(c);
    nlohmann::json rows = nlohmann::json::array();
    if (!g->json) {
      std::printf("%d seeds; tremor 0.5 mm 0.3°, a dropout and a freeze every 2 s, a false position every second\n", g->seeds);
      std::printf("gesture       frames  classified: all frames worst / mean, reported frames worst  recognised after (worst)  spurious switches\n");
    }
    for (const GestureCase& c : cases) {
      double worst = 1, sum = 0, late = 0, worst_reported = 1;
      int frames = 0, spurious = 0;
      for (int seed = 1; seed <= g->seeds; ++seed) {
        const GestureScore s = ScoreGestureCase(c, NoisyHands(static_cast<uint64_t>(seed)));
        worst = std::min(worst, s.fraction());
        worst_reported = std::min(worst_reported, s.reported_fraction());
        sum += s.fraction();
        late = std::max(late, s.recognised_after_s < 0 ? 1e9 : s.recognised_after_s);
        frames = s.frames;
        spurious += s.spurious_switches;
      }
      rows.push_back({{"gesture", c.name}, {"frames", frames}, {"worst_fraction", worst}, {"mean_fraction", sum / g->seeds},
                      {"worst_reported_fraction", worst_reported},
                      {"worst_recognised_s", late}, {"spurious_switches", spurious}});
      if (!g->json) {
        std::printf("%-12s  %6d  %22.1f%% / %5.1f%%, %20.1f%%  %21.0f ms  %17d\n", c.name.c_str(), frames, 100 * worst,
                    100 * sum / g->seeds, 100 * worst_reported, 1000 * late, spurious);
      }
    }
    if (g->json) std::printf("%s\n", nlohmann::json{{"seeds", g->seeds}, {"rows", rows}}.dump(2).c_str());
  });

  // What the recognisers make of a recording.
  struct GesturesArgs {
    std::string file, states, calibration;
    bool map = false, json = false;
  };
  auto r = std::make_shared<GesturesArgs>();
  CLI::App* gestures = interact->add_subcommand("gestures", "Run the object (or map) gestures over a recording: modes, rotation, states");
  gestures->add_option("FILE", r->file, "A Leap recording")->required();
  gestures->add_flag("--map", r->map, "Map navigation (pan, rotate, zoom) instead of the object gestures");
  gestures->add_option("--calibration", r->calibration, "A Leap calibration (lfd-leap-calibration JSON): gestures in display axes");
  gestures->add_option("--states", r->states, "Write the state after every frame as JSON lines");
  gestures->add_flag("--json", r->json, "Print JSON (frames, modes {mode: frames}, and for the object turned_deg {x, y, z})");
  gestures->callback([r] {
    const LeapRecording rec = ReadLeapRecording(r->file);
    HandTrackOptions tracking;
    if (!r->calibration.empty()) {
      tracking.display_from_leap = LeapCalibration::FromJson(JsonValue::Load(r->calibration)).display_from_leap;
    }
    std::string lines;
    nlohmann::json modes = nlohmann::json::object();
    nlohmann::json out = {{"file", r->file}, {"frames", rec.frames.size()}};
    if (r->map) {
      MapNavigationOptions o;
      o.tracking = tracking;
      MapNavigator nav(o);
      for (const LeapFrame& f : rec.frames) {
        const MapNavigationState& s = nav.Update(f);
        modes[MapGestureName(s.mode)] = modes.value(MapGestureName(s.mode), 0) + 1;
        if (!r->states.empty()) lines += s.ToJson().dump() + "\n";
      }
      out["camera"] = nav.state().ToJson();
    } else {
      ObjectGestureOptions o;
      o.tracking = tracking;
      ObjectGestures obj(ExtentsBox::Unbounded(), o);
      for (const LeapFrame& f : rec.frames) {
        const ObjectGestureState& s = obj.Update(f);
        modes[ObjectGestureName(s.mode)] = modes.value(ObjectGestureName(s.mode), 0) + 1;
        if (!r->states.empty()) lines += s.ToJson().dump() + "\n";
      }
      out["turned_deg"] = RotationOfRecording(rec.frames, o).ToJson()["turned_deg"];
      out["rejected"] = {{"jumps", obj.tracker().rejected_jumps()}, {"out_of_range", obj.tracker().rejected_out_of_range()},
                         {"confidence", obj.tracker().rejected_confidence()}};
    }
    out["modes"] = modes;
    if (!r->states.empty()) WriteFileAtomic(r->states, lines);
    if (r->json) {
      std::printf("%s\n", out.dump(2).c_str());
      return;
    }
    std::printf("%s: %zu frames;", r->file.c_str(), rec.frames.size());
    for (const auto& [mode, n] : modes.items()) std::printf(" %s %d", mode.c_str(), n.get<int>());
    if (!r->map) {
      const auto& d = out["turned_deg"];
      std::printf("; the object turned %.0f° about x, %.0f° about y, %.0f° about z", d["x"].get<double>(), d["y"].get<double>(),
                  d["z"].get<double>());
    }
    std::printf("\n");
  });

}

}  // namespace lfd::cli

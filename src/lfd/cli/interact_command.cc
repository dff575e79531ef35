// lfd interact …: hands in front of the display (docs/interaction.md).
#include <algorithm>
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "lfd/cli/commands.h"
#include "lfd/display/display_json.h"
#include "lfd/interact/leap_calibration.h"
#include "lfd/interact/leap_recording.h"

namespace lfd::cli {

void AddInteractCommands(CLI::App& app) {
  CLI::App* interact = app.add_subcommand("interact", "Hand interaction: Leap Motion frames, gestures, touch");
  interact->require_subcommand(1);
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
}

}  // namespace lfd::cli

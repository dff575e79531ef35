// lfd interact …: hands in front of the display (docs/interaction.md).
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "lfd/cli/commands.h"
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
}

}  // namespace lfd::cli

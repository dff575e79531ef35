#pragma once
// The `lfd` command: one file per subcommand group, each adding its subcommands to the app.
// A subcommand's callback does the work; errors leave it as exceptions that main() turns into
// exit codes (see main.cc).

#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Core>

#include "lfd/display/display.h"

namespace lfd::cli {

// Bad usage that CLI11 cannot see (e.g. an --out path with the wrong extension): exit code 2.
class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& message) : std::runtime_error(message) {}
};

void AddDisplayCommands(CLI::App& app);
void AddDisplayCalibrationCommands(CLI::App& display);  // `lfd display patterns`, `simulate-photos`, `calibrate`
void AddRigCommands(CLI::App& app);
void AddSceneCommands(CLI::App& app);
void AddEmulateCommands(CLI::App& app);
void AddConvertCommand(CLI::App& app);
void AddReduceCommands(CLI::App& app);
void AddQualityCommand(CLI::App& app);
void AddStudyCommands(CLI::App& app);
void AddDemoCommand(CLI::App& app);
void AddRetargetCommands(CLI::App& app);
void AddRetargetStudyCommand(CLI::App& study);  // `lfd study retargeting`
void AddClusterCommands(CLI::App& app);         // `lfd frontend`, `lfd node`, `lfd cluster run`
void AddInteractCommands(CLI::App& app);        // `lfd interact info`, `gestures`, …
void AddGlCommands(CLI::App& app);             // `lfd gl run`, `lfd gl info`
void AddServeCommands(CLI::App& app);           // `lfd serve`
void AddInteractLiveCommands(CLI::App& interact);  // `lfd interact serve`, `lfd interact live`
void AddInteractPlayCommand(CLI::App& interact);   // `lfd interact play`
void AddInteractStudyCommand(CLI::App& interact);  // `lfd interact touch-study`

// Runs the whole command line; returns the process exit code (0 ok, 1 failure, 2 bad usage).
int Run(int argc, char** argv);

// Throws UsageError unless `path` ends with `extension` (e.g. ".png").
void RequireExtension(const std::string& option, const std::string& path, const std::string& extension);

// "a:b" → [a, b); UsageError naming `option` otherwise.
std::pair<int, int> ParseRange(const std::string& option, const std::string& text);

// --pixel-samples S: rays a pixel side whose mean is a ray-traced pixel's colour
// (renderers.h PixelSampling), 1 … PixelSampling::kMaxPerAxis, default what *per_axis holds.
void AddPixelSamplesOption(CLI::App* command, int* per_axis);

// "x,y,z" → a vector; UsageError naming `option` otherwise.
Eigen::Vector3d ParseVector3(const std::string& option, const std::string& text);
// An eye "x,y,z" in display mm, also within the range lfd renders for (display_geometry.h
// CheckEyePosition: finite, within ±100000 mm, in front of the screen); UsageError (not three
// numbers) or InputError (out of that range) naming `option`.
Eigen::Vector3d ParseEye(const std::string& option, const std::string& text);

}  // namespace lfd::cli

#pragma once
// What lfd writes, and the rules that keep it from destroying anything else (DESIGN.md
// "Reliability rules", docs/reliability.md):
// - a file is written to a hidden temporary beside its target and renamed over it when whole;
// - a folder is staged beside its target and renamed into place when whole;
// - an existing folder is replaced only when it is empty, or when lfd wrote it as the same kind
//   of output and it holds nothing but the files its marker lists;
// - an output is never an input, inside one or around one;
// - an interrupted run's staging is removed (SIGINT/SIGTERM at once through
//   RemoveActiveStaging(); after kill -9 by the next run into the same target).

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace lfd {

// Writes `contents` to `path` atomically (temporary file + rename). Creates missing parent
// folders. Throws InputError naming the file when it cannot be written.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view contents);

// A hidden temporary path beside `target` (same folder, so a rename is atomic), ending in
// `suffix` (e.g. ".mp4" for writers that pick the format by extension). Creates the folder.
// The path is registered as this run's staging until MoveIntoPlace() (an interrupt removes it).
std::filesystem::path TemporaryPathBeside(const std::filesystem::path& target, std::string_view suffix = "");
// Renames a finished temporary file over `target`; on failure removes it and throws
// InputError naming `target`.
void MoveIntoPlace(const std::filesystem::path& temporary, const std::filesystem::path& target);

// The marker file lfd leaves in every folder it writes. It is JSON: the lfd version, the
// command line, the kind of output and the list of every file and folder lfd put there
// (folders end in '/'). A folder without it is the user's and is never replaced.
inline constexpr const char* kOutputMarkerName = ".lfd-output";

// The command line recorded in every marker from now on (the CLI sets it once at start;
// library callers get none).
void SetOutputMarkerCommand(const std::string& command_line);

// Kinds of output folder: a command replaces only a folder of its own kind. A few are shared by
// several commands because the folders are interchangeable (module images from a render and
// from a conversion); the rest are one command's.
namespace output_kind {
inline constexpr std::string_view kModuleImages = "module images";
inline constexpr std::string_view kCapture = "capture";
inline constexpr std::string_view kDepthMaps = "depth maps";
inline constexpr std::string_view kUsageMasks = "usage masks";
inline constexpr std::string_view kPackedFrame = "packed frame";
inline constexpr std::string_view kUnpackedFrame = "unpacked camera images";
inline constexpr std::string_view kEmulatedViews = "emulated views";
inline constexpr std::string_view kQualityReport = "quality report";
inline constexpr std::string_view kStudy = "study report";
inline constexpr std::string_view kDemo = "demo report";
inline constexpr std::string_view kCalibrationPhotos = "calibration photos";
inline constexpr std::string_view kCalibrationPatterns = "calibration patterns";
inline constexpr std::string_view kRetargetPlots = "retargeting plots";
inline constexpr std::string_view kGlRecording = "gl recording";
inline constexpr std::string_view kGlComparison = "gl comparison";
inline constexpr std::string_view kNodeFrames = "render node frames";
inline constexpr std::string_view kInteraction = "interaction replay";
inline constexpr std::string_view kTouchStudy = "touch study";
// A folder lfd keeps adding to (the viewer's jobs) and never replaces: see ClaimWorkFolder.
inline constexpr std::string_view kViewerWork = "viewer work folder";
}  // namespace output_kind

// Throws InputError unless `target` may receive a folder output of `kind`: it does not exist,
// is an empty folder, or is a folder lfd wrote as that kind holding only the files its marker
// lists. The message names `target`, says why, and names the first foreign file.
void RequireReplaceableOutputFolder(const std::filesystem::path& target, std::string_view kind);

// A folder lfd keeps using and adding to (the viewer's work folder, where users also put
// captures): it must be new, empty, or already claimed for `kind`. Writes the marker (without a
// file list: such a folder is never replaced) and creates the folder. InputError otherwise.
void ClaimWorkFolder(const std::filesystem::path& folder, std::string_view kind);

// Throws InputError naming `output_name` and the input unless `output` is apart from every
// input: not the same file or folder, not inside an input folder, and not a folder around an
// input (canonical paths, symbolic links followed). Inputs that do not exist are skipped.
struct NamedPath {
  std::string name;  // what the user gave it as: an option ("--capture") or a field
  std::filesystem::path path;
};
void RequireOutputApartFromInputs(const NamedPath& output, const std::vector<NamedPath>& inputs);

// A folder written in full or not at all: files go into a hidden staging folder beside
// `target`, and Commit() renames it to `target`. The constructor refuses (InputError, nothing
// touched) a target that RequireReplaceableOutputFolder refuses, and removes stale staging
// folders of dead lfd processes beside it; Commit() checks again, writes the marker with the
// list of what was written and replaces an older folder of the same kind. If Commit() is never
// reached (an error), the staging folder is removed and `target` is untouched.
class StagingFolder {
 public:
  StagingFolder(std::filesystem::path target, std::string_view kind);
  ~StagingFolder();
  StagingFolder(const StagingFolder&) = delete;
  StagingFolder& operator=(const StagingFolder&) = delete;

  const std::filesystem::path& path() const { return staging_; }  // write here
  const std::filesystem::path& target() const { return target_; }
  void Commit();

 private:
  std::filesystem::path target_, staging_;
  std::string kind_;
  bool committed_ = false;
};

// Removes every staging folder and temporary file this process has open. Safe from any thread.
void RemoveActiveStaging();
// The same for an interrupt (the CLI's SIGINT and SIGTERM thread, just before the process
// ends): it keeps the registry's lock, so that no other thread can start a new temporary file
// or staging folder in between.
void RemoveActiveStagingAndHoldWriters();

// Removes, beside `target`, the staging folders and temporary files of `target` left by lfd
// processes that are no longer alive (kill -9, a crash), and only those: their name is lfd's
// `.NAME.tmp-PID-HEX…`, their PID is not running, and a staging folder holds lfd's marker (or
// no file at all). A previous output a dead commit moved aside (`….old`) is put back when the
// target is missing, and otherwise removed only when it holds nothing but its listed files.
// Returns how many it removed.
int RemoveStaleStagingBeside(const std::filesystem::path& target);

}  // namespace lfd

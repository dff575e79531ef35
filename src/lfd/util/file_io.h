#pragma once
// Whole-file reads and crash-safe writes: a write goes to a temporary file beside the target
// and is renamed over it only when complete, so a failed or interrupted write never leaves a
// half-written file or destroys the previous one.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace lfd {

// Throws InputError naming the file when it is missing or unreadable.
std::string ReadTextFile(const std::filesystem::path& path);

// Writes `contents` to `path` atomically (temporary file + rename). Creates missing parent
// folders. Throws InputError naming the file when it cannot be written.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view contents);

// A hidden temporary path beside `target` (same folder, so a rename is atomic), ending in
// `suffix` (e.g. ".mp4" for writers that pick the format by extension). Creates the folder.
std::filesystem::path TemporaryPathBeside(const std::filesystem::path& target, std::string_view suffix = "");
// Renames a finished temporary file over `target`; on failure removes it and throws
// InputError naming `target`.
void MoveIntoPlace(const std::filesystem::path& temporary, const std::filesystem::path& target);

// The marker file lfd leaves in every folder it writes (DESIGN.md "Reliability rules"): it holds
// the lfd version and the command that wrote the folder, and it is what allows lfd to replace
// that folder later. A folder without it is the user's and is never replaced.
inline constexpr const char* kOutputMarkerName = ".lfd-output";

// The text written into every marker from now on (the CLI sets the command line once at start;
// library callers get "lfd <version>").
void SetOutputMarkerCommand(const std::string& command_line);
std::string OutputMarkerText();

// Throws InputError unless `target` may receive a folder output: it does not exist, is an empty
// folder, or is a folder holding lfd's marker. The message names `target` and says why.
void RequireReplaceableOutputFolder(const std::filesystem::path& target);

// A folder written in full or not at all: files go into a hidden staging folder beside
// `target`, and Commit() renames it to `target`. The constructor refuses (InputError, nothing
// touched) a target that exists but is a file, or a non-empty folder lfd did not write (no
// marker); Commit() checks again, writes the marker and replaces an older lfd-written folder.
// If Commit() is never reached (an error), the staging folder is removed and `target` is
// untouched.
class StagingFolder {
 public:
  explicit StagingFolder(std::filesystem::path target);
  ~StagingFolder();
  StagingFolder(const StagingFolder&) = delete;
  StagingFolder& operator=(const StagingFolder&) = delete;

  const std::filesystem::path& path() const { return staging_; }  // write here
  const std::filesystem::path& target() const { return target_; }
  void Commit();

 private:
  std::filesystem::path target_, staging_;
  bool committed_ = false;
};

// True when `argument` should be read as a file path rather than a preset name: it contains
// a '/', ends in ".json", or names an existing file.
bool LooksLikeFilePath(const std::string& argument);

}  // namespace lfd

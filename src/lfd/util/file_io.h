#pragma once
// Whole-file reads (the writing half, atomic files and output folders, is output_files.h).

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace lfd {

// The most bytes one input file of a kind may have (docs/reliability.md, "Size limits"): what
// any real file of that kind needs, many times over, and what lfd can hold in memory. The kind
// names the bound in errors.
struct FileSizeBound {
  uint64_t max_bytes;
  const char* kind;  // "a JSON file"
};
inline constexpr FileSizeBound kJsonFileBound{uint64_t{64} << 20, "a JSON file"};
// OBJ, MTL, glTF and GLB files and each glTF buffer.
inline constexpr FileSizeBound kModelFileBound{uint64_t{1} << 30, "a model file"};
// A capture video (read a frame at a time, never whole): hours of 4K H.264.
inline constexpr FileSizeBound kVideoFileBound{uint64_t{256} << 30, "a video file"};
// A 16384² one-channel float PFM (the largest depth map lfd reads) and its header.
inline constexpr FileSizeBound kImageFileBound{(uint64_t{1} << 30) + (uint64_t{64} << 10), "an image file"};
// Anything else read whole (OpenCV calibration files, GL streams, Leap recordings, which may
// pass tighter bounds of their own).
inline constexpr FileSizeBound kInputFileBound{uint64_t{1} << 30, "an input file"};

// Reads a whole regular file. Throws InputError naming the file when it is missing, a folder, a
// special file (character or block device, FIFO, socket: /dev/zero would never end, a FIFO
// would block), or larger than `bound` — checked by its size before reading, and again while
// reading, since a file may grow.
std::string ReadTextFile(const std::filesystem::path& path, FileSizeBound bound = kInputFileBound);

// Throws InputError naming `path` unless it is an existing regular file (symbolic links are
// followed) of at most `bound` bytes; for readers that stream a file rather than read it whole.
void RequireRegularFile(const std::filesystem::path& path, FileSizeBound bound = kInputFileBound);

// True when `file` lies inside `folder` (not the folder itself), compared as canonical paths:
// symbolic links followed, "." and ".." resolved (std::filesystem::weakly_canonical, so `file`
// need not exist).
bool LiesInsideFolder(const std::filesystem::path& folder, const std::filesystem::path& file);

// The file that `reference` — a path read from a file (a glTF URI, already URL-decoded; an OBJ
// mtllib or map_Kd) — names, resolved against `folder`: its canonical path. Throws InputError
// "<what>: "<reference>" lies outside <folder_kind> <folder> …" when it escapes the folder
// (`..`, an absolute path elsewhere, a symbolic link pointing out), and refuses empty references
// and ones holding a NUL byte (which a system call would cut short).
std::filesystem::path ResolveInsideFolder(const std::filesystem::path& folder, const std::string& reference,
                                          const std::string& what, std::string_view folder_kind);

// True when `argument` should be read as a file path rather than a preset name: it contains
// a '/', ends in ".json", or names an existing file.
bool LooksLikeFilePath(const std::string& argument);

}  // namespace lfd

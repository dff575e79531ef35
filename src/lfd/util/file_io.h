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

// True when `argument` should be read as a file path rather than a preset name: it contains
// a '/', ends in ".json", or names an existing file.
bool LooksLikeFilePath(const std::string& argument);

}  // namespace lfd

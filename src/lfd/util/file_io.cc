#include "lfd/util/file_io.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "lfd/util/error.h"
#include "lfd/util/version.h"

namespace lfd {

std::string ReadTextFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    ThrowInputError("{}: no such file", path.string());
  }
  if (std::filesystem::is_directory(path, ec)) {
    ThrowInputError("{}: is a folder, expected a file", path.string());
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError("{}: cannot open for reading: {}", path.string(), std::strerror(errno));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) ThrowInputError("{}: read failed", path.string());
  return buffer.str();
}

namespace {

std::string& MarkerCommand() {
  static std::string command;
  return command;
}

}  // namespace

void SetOutputMarkerCommand(const std::string& command_line) { MarkerCommand() = command_line; }

std::string OutputMarkerText() {
  std::string text = fmt::format("written by lfd {}\n", LfdVersion());
  if (!MarkerCommand().empty()) text += "command: " + MarkerCommand() + "\n";
  return text;
}

void RequireReplaceableOutputFolder(const std::filesystem::path& target) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::symlink_status(target, ec);
  if (ec || status.type() == std::filesystem::file_type::not_found) return;
  if (status.type() == std::filesystem::file_type::symlink) {
    ThrowInputError("{}: is a symbolic link; lfd writes output folders only where nothing or an lfd output folder is",
                    target.string());
  }
  if (status.type() != std::filesystem::file_type::directory) {
    ThrowInputError("{}: exists and is not a folder; choose another output folder", target.string());
  }
  if (std::filesystem::is_regular_file(target / kOutputMarkerName, ec)) return;
  if (std::filesystem::is_empty(target, ec) && !ec) return;
  ThrowInputError(
      "{}: exists and holds files lfd did not write (no {} marker); lfd never replaces such a folder. Choose a new "
      "or empty folder, or move those files away",
      target.string(), kOutputMarkerName);
}

StagingFolder::StagingFolder(std::filesystem::path target) : target_(std::move(target)) {
  if (target_.filename().empty()) target_ = target_.parent_path();  // "out/" → "out"
  RequireReplaceableOutputFolder(target_);
  std::error_code ec;
  const std::filesystem::path parent = target_.has_parent_path() ? target_.parent_path() : ".";
  std::filesystem::create_directories(parent, ec);
  if (ec) ThrowInputError("{}: cannot create folder {}: {}", target_.string(), parent.string(), ec.message());
  std::random_device rd;
  staging_ = parent / fmt::format(".{}.tmp-{}-{:x}", target_.filename().string(), getpid(), rd());
  std::filesystem::create_directory(staging_, ec);
  if (ec) ThrowInputError("{}: cannot write there: {}", target_.string(), ec.message());
}

StagingFolder::~StagingFolder() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove_all(staging_, ec);
  }
}

void StagingFolder::Commit() {
  // Checked again: the target may have appeared or been filled while the output was made.
  RequireReplaceableOutputFolder(target_);
  WriteFileAtomic(staging_ / kOutputMarkerName, OutputMarkerText());
  std::error_code ec;
  std::filesystem::path old;
  if (std::filesystem::exists(target_, ec)) {
    old = staging_.string() + ".old";
    std::filesystem::rename(target_, old, ec);
    if (ec) ThrowInputError("{}: cannot replace the folder: {}", target_.string(), ec.message());
  }
  std::filesystem::rename(staging_, target_, ec);
  if (ec) {
    const std::string reason = ec.message();
    if (!old.empty()) std::filesystem::rename(old, target_, ec);
    ThrowInputError("{}: cannot move the finished output into place: {}", target_.string(), reason);
  }
  committed_ = true;
  if (!old.empty()) std::filesystem::remove_all(old, ec);
}

bool LooksLikeFilePath(const std::string& argument) {
  std::error_code ec;
  return argument.find('/') != std::string::npos || argument.ends_with(".json") ||
         std::filesystem::exists(argument, ec);
}

std::filesystem::path TemporaryPathBeside(const std::filesystem::path& target, std::string_view suffix) {
  std::error_code ec;
  const std::filesystem::path parent = target.has_parent_path() ? target.parent_path() : ".";
  std::filesystem::create_directories(parent, ec);
  if (ec) ThrowInputError("{}: cannot create folder {}: {}", target.string(), parent.string(), ec.message());
  std::random_device rd;
  return parent / fmt::format(".{}.tmp-{}-{:x}{}", target.filename().string(), getpid(), rd(), suffix);
}

void MoveIntoPlace(const std::filesystem::path& temporary, const std::filesystem::path& target) {
  std::error_code ec;
  std::filesystem::rename(temporary, target, ec);
  if (ec) {
    const std::string reason = ec.message();
    std::filesystem::remove(temporary, ec);
    ThrowInputError("{}: cannot replace the file: {}", target.string(), reason);
  }
}

void WriteFileAtomic(const std::filesystem::path& path, std::string_view contents) {
  const std::filesystem::path temp = TemporaryPathBeside(path);
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (!f) ThrowInputError("{}: cannot write: {}", path.string(), std::strerror(errno));
  const size_t written = std::fwrite(contents.data(), 1, contents.size(), f);
  const bool flushed = std::fflush(f) == 0 && fsync(fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (written != contents.size() || !flushed || !closed) {
    const std::string reason = std::strerror(errno);
    std::error_code ec;
    std::filesystem::remove(temp, ec);
    ThrowInputError("{}: write failed: {}", path.string(), reason);
  }
  MoveIntoPlace(temp, path);
}

}  // namespace lfd

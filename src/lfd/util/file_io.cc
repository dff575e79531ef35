#include "lfd/util/file_io.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "lfd/util/error.h"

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

bool LooksLikeFilePath(const std::string& argument) {
  std::error_code ec;
  return argument.find('/') != std::string::npos || argument.ends_with(".json") ||
         std::filesystem::exists(argument, ec);
}

void WriteFileAtomic(const std::filesystem::path& path, std::string_view contents) {
  std::error_code ec;
  const std::filesystem::path parent = path.has_parent_path() ? path.parent_path() : ".";
  std::filesystem::create_directories(parent, ec);
  if (ec) ThrowInputError("{}: cannot create folder {}: {}", path.string(), parent.string(), ec.message());

  std::random_device rd;
  const std::filesystem::path temp =
      parent / fmt::format(".{}.tmp-{}-{:x}", path.filename().string(), getpid(), rd());
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (!f) ThrowInputError("{}: cannot write: {}", path.string(), std::strerror(errno));
  const size_t written = std::fwrite(contents.data(), 1, contents.size(), f);
  const bool flushed = std::fflush(f) == 0 && fsync(fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (written != contents.size() || !flushed || !closed) {
    const std::string reason = std::strerror(errno);
    std::filesystem::remove(temp, ec);
    ThrowInputError("{}: write failed: {}", path.string(), reason);
  }
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    const std::string reason = ec.message();
    std::filesystem::remove(temp, ec);
    ThrowInputError("{}: cannot replace the file: {}", path.string(), reason);
  }
}

}  // namespace lfd

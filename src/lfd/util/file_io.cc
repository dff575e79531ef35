#include "lfd/util/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "lfd/util/error.h"

namespace lfd {

namespace {

std::string DescribeBound(FileSizeBound bound) {
  return fmt::format("the {} bytes ({:.1f} MiB) {} may have", bound.max_bytes,
                     static_cast<double>(bound.max_bytes) / (1 << 20), bound.kind);
}

const char* SpecialFileType(mode_t mode) {
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// The checks on a stat of `path` that ReadTextFile and RequireRegularFile share.
void CheckStat(const std::filesystem::path& path, const struct stat& st, FileSizeBound bound) {
  if (S_ISDIR(st.st_mode)) ThrowInputError("{}: is a folder, expected a file", path.string());
  if (!S_ISREG(st.st_mode)) {
    ThrowInputError("{}: is {}; lfd reads inputs only from regular files", path.string(),
                    SpecialFileType(st.st_mode));
  }
  if (static_cast<uint64_t>(st.st_size) > bound.max_bytes) {
    ThrowInputError("{}: {} bytes, more than {}", path.string(), static_cast<uint64_t>(st.st_size),
                    DescribeBound(bound));
  }
}

void StatOrThrow(const std::filesystem::path& path, struct stat* st) {
  if (::stat(path.c_str(), st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) ThrowInputError("{}: no such file", path.string());
    ThrowInputError("{}: cannot read: {}", path.string(), std::strerror(errno));
  }
}

}  // namespace

void RequireRegularFile(const std::filesystem::path& path, FileSizeBound bound) {
  struct stat st {};
  StatOrThrow(path, &st);
  CheckStat(path, st, bound);
}

std::string ReadTextFile(const std::filesystem::path& path, FileSizeBound bound) {
  // Checked before opening: opening a FIFO would block until something writes to it.
  RequireRegularFile(path, bound);
  // O_NONBLOCK as well, in case the path is swapped for a FIFO between the stat and the open;
  // the fstat below is what decides.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) ThrowInputError("{}: cannot open for reading: {}", path.string(), std::strerror(errno));
  struct FdCloser {
    int fd;
    ~FdCloser() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) ThrowInputError("{}: cannot read: {}", path.string(), std::strerror(errno));
  CheckStat(path, st, bound);
  std::string text;
  text.reserve(static_cast<size_t>(st.st_size));
  // The read itself is bounded too: a file may grow after the stat (a log, a recording being written).
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      ThrowInputError("{}: read failed: {}", path.string(), std::strerror(errno));
    }
    if (n == 0) break;
    if (text.size() + static_cast<size_t>(n) > bound.max_bytes) {
      ThrowInputError("{}: grew past {} while being read", path.string(), DescribeBound(bound));
    }
    text.append(buffer, static_cast<size_t>(n));
  }
  return text;
}

namespace {

// `p` without a trailing empty component ("model/" → "model"), so that component-wise
// comparisons see the folder itself.
std::filesystem::path WithoutTrailingSeparator(std::filesystem::path p) {
  if (p.has_relative_path() && p.filename().empty()) p = p.parent_path();
  return p;
}

bool CanonicalOf(const std::filesystem::path& p, std::filesystem::path* out) {
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(p, ec);
  if (ec) return false;
  *out = WithoutTrailingSeparator(std::filesystem::weakly_canonical(absolute, ec));
  return !ec;
}

bool CanonicalInside(const std::filesystem::path& folder, const std::filesystem::path& file) {
  auto f = folder.begin(), g = file.begin();
  for (; f != folder.end(); ++f, ++g) {
    if (g == file.end() || *f != *g) return false;
  }
  return g != file.end();
}

}  // namespace

bool LiesInsideFolder(const std::filesystem::path& folder, const std::filesystem::path& file) {
  std::filesystem::path canonical_folder, canonical_file;
  return CanonicalOf(folder, &canonical_folder) && CanonicalOf(file, &canonical_file) &&
         CanonicalInside(canonical_folder, canonical_file);
}

std::filesystem::path ResolveInsideFolder(const std::filesystem::path& folder, const std::string& reference,
                                          const std::string& what, std::string_view folder_kind) {
  const std::string folder_name = folder.empty() ? "." : folder.string();
  if (reference.empty()) ThrowInputError("{}: an empty path; expected a file inside {} {}", what, folder_kind, folder_name);
  if (reference.find('\0') != std::string::npos) {
    ThrowInputError("{}: the path holds a NUL byte; expected a file name inside {} {}", what, folder_kind, folder_name);
  }
  const std::filesystem::path given(reference);
  const std::filesystem::path candidate = given.is_absolute() ? given : (folder.empty() ? "." : folder) / given;
  std::filesystem::path canonical_folder, canonical_file;
  if (!CanonicalOf(folder.empty() ? "." : folder, &canonical_folder) || !CanonicalOf(candidate, &canonical_file)) {
    ThrowInputError("{}: \"{}\" cannot be resolved inside {} {}", what, reference, folder_kind, folder_name);
  }
  if (!CanonicalInside(canonical_folder, canonical_file)) {
    ThrowInputError("{}: \"{}\" lies outside {} {} (it resolves to {}); lfd reads only files inside it", what,
                    reference, folder_kind, folder_name, canonical_file.string());
  }
  return canonical_file;
}

bool LooksLikeFilePath(const std::string& argument) {
  std::error_code ec;
  return argument.find('/') != std::string::npos || argument.ends_with(".json") ||
         std::filesystem::exists(argument, ec);
}

}  // namespace lfd

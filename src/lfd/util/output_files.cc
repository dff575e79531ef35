#include "lfd/util/output_files.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <optional>
#include <random>
#include <set>

#include <nlohmann/json.hpp>

#include "lfd/util/error.h"
#include "lfd/util/version.h"

namespace lfd {
namespace fs = std::filesystem;

namespace {

// A marker lists every file of its folder; a demo's holds a few thousand names.
constexpr std::uintmax_t kMaxMarkerBytes = 16u << 20;

std::string& MarkerCommand() {
  static std::string command;
  return command;
}

// What this process is writing now: staging folders, temporary files and the old folder of a
// commit in progress, so that an interrupt can remove them (RemoveActiveStaging).
struct ActiveStaging {
  std::mutex mutex;
  std::set<std::string> paths;
};
ActiveStaging& Active() {
  static ActiveStaging* active = new ActiveStaging;  // never destroyed: a signal may come at exit
  return *active;
}
void Register(const fs::path& path) {
  std::lock_guard<std::mutex> lock(Active().mutex);
  Active().paths.insert(path.string());
}
void Unregister(const fs::path& path) {
  std::lock_guard<std::mutex> lock(Active().mutex);
  Active().paths.erase(path.string());
}

// Under Active().mutex.
void RemoveActiveStagingLocked() {
  for (const std::string& path : Active().paths) {
    // Renamed first: another thread still writing into the folder then fails on the missing
    // path instead of refilling what is being removed.
    std::error_code ec;
    const std::string doomed = path + ".removing";
    fs::rename(path, doomed, ec);
    fs::remove_all(ec ? fs::path(path) : fs::path(doomed), ec);
  }
  Active().paths.clear();
}

// `.NAME.tmp-PID-HEX`: the prefix every staging path of `target` starts with.
std::string StagingPrefix(const fs::path& target) { return fmt::format(".{}.tmp-", target.filename().string()); }

fs::path StagingPathBeside(const fs::path& target, std::string_view suffix) {
  std::random_device rd;
  const fs::path parent = target.has_parent_path() ? target.parent_path() : ".";
  return parent / fmt::format("{}{}-{:08x}{}", StagingPrefix(target), getpid(), rd(), suffix);
}

// "" → an InputError: an empty path would stage beside the current folder and fail at the end.
fs::path NormalisedTarget(const fs::path& target, const char* what) {
  if (target.empty()) ThrowInputError("{}: expected a path, got an empty one", what);
  fs::path t = target.lexically_normal();
  if (t.filename().empty()) t = t.parent_path();  // "out/" → "out"
  if (t.empty() || t.filename() == "." || t.filename() == "..") t = fs::absolute(target).lexically_normal();
  if (t.filename().empty()) t = t.parent_path();
  return t;
}

std::optional<nlohmann::json> ReadMarker(const fs::path& folder) {
  const fs::path marker = folder / kOutputMarkerName;
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(marker, ec))) return std::nullopt;
  const std::uintmax_t size = fs::file_size(marker, ec);
  if (ec || size > kMaxMarkerBytes) return nlohmann::json();  // unreadable: not a usable marker
  std::ifstream in(marker, std::ios::binary);
  std::string text(size, '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  const nlohmann::json json = nlohmann::json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  return json.is_discarded() ? nlohmann::json() : json;
}

std::string MarkerText(std::string_view kind, const std::optional<std::vector<std::string>>& files) {
  nlohmann::json marker = {{"written_by", fmt::format("lfd {}", LfdVersion())}, {"kind", std::string(kind)}};
  if (!MarkerCommand().empty()) marker["command"] = MarkerCommand();
  marker["files"] = files ? nlohmann::json(*files) : nlohmann::json(nullptr);
  return marker.dump(1) + "\n";
}

// Every file and folder under `folder` (relative, '/'-separated, folders ending in '/'),
// the marker left out; symbolic links are listed as files and never followed.
std::vector<std::string> ListTree(const fs::path& folder) {
  std::vector<std::string> names;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(folder, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    std::string name = it->path().lexically_relative(folder).generic_string();
    if (name == kOutputMarkerName) continue;
    if (it->is_directory(ec) && !it->is_symlink(ec)) name += "/";
    names.push_back(std::move(name));
  }
  if (ec) ThrowInputError("{}: cannot list the folder: {}", folder.string(), ec.message());
  std::sort(names.begin(), names.end());
  return names;
}

// Why `target` may not be replaced by an output of `kind`; empty when it may.
std::string WhyNotReplaceable(const fs::path& target, std::string_view kind) {
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(target, ec);
  if (ec || status.type() == fs::file_type::not_found) return "";
  if (status.type() == fs::file_type::symlink) {
    return "is a symbolic link; lfd writes output folders only where nothing or an lfd output folder is";
  }
  if (status.type() != fs::file_type::directory) return "exists and is not a folder; choose another output folder";
  if (fs::is_empty(target, ec) && !ec) return "";
  const std::optional<nlohmann::json> marker = ReadMarker(target);
  if (!marker) {
    return fmt::format(
        "exists and holds files lfd did not write (no {} marker); lfd never replaces such a folder. Choose a new or "
        "empty folder, or move those files away",
        kOutputMarkerName);
  }
  if (!marker->is_object() || !marker->contains("kind") || !(*marker)["kind"].is_string() ||
      !marker->contains("files")) {
    return fmt::format(
        "holds an {} marker without the list of what lfd wrote (written before lfd's markers listed their "
        "files, or damaged), so lfd cannot tell its files from yours and did not write the rest. Remove the folder yourself or "
        "choose another",
        kOutputMarkerName);
  }
  const std::string their_kind = (*marker)["kind"].get<std::string>();
  if (their_kind != kind) {
    return fmt::format(
        "is an lfd output of another kind (\"{}\"{}); this command writes \"{}\" and replaces only a folder of its own "
        "kind. Choose another folder",
        their_kind, marker->contains("command") ? ", written by `" + (*marker)["command"].dump() + "`" : "", kind);
  }
  const nlohmann::json& files = (*marker)["files"];
  if (!files.is_array()) return "is a folder lfd keeps adding to, which is never replaced. Choose another folder";
  std::set<std::string> listed;
  for (const auto& f : files) {
    if (f.is_string()) listed.insert(f.get<std::string>());
  }
  for (const std::string& name : ListTree(target)) {
    if (!listed.count(name)) {
      return fmt::format(
          "holds {}, which lfd did not write (its {} marker does not list it); lfd never deletes your files. Move it "
          "away or choose another folder",
          name, kOutputMarkerName);
    }
  }
  return "";
}

bool IsInside(const fs::path& inner, const fs::path& outer) {  // both canonical; outer a prefix of inner
  const auto [io, ii] = std::mismatch(outer.begin(), outer.end(), inner.begin(), inner.end());
  return io == outer.end();
}

bool ProcessIsAlive(long pid) { return kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM; }

// The PID of an lfd staging path of `target` (`.NAME.tmp-PID-HEX…`), or -1.
long StagingPid(const std::string& name, const std::string& prefix) {
  if (!name.starts_with(prefix)) return -1;
  size_t i = prefix.size(), digits = 0;
  long pid = 0;
  while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i])) && digits < 10) {
    pid = pid * 10 + (name[i++] - '0');
    ++digits;
  }
  if (digits == 0 || i >= name.size() || name[i] != '-') return -1;
  size_t hex = 0;
  while (++i < name.size() && std::isxdigit(static_cast<unsigned char>(name[i]))) ++hex;
  // StagingPathBeside writes exactly 8 hex digits, then a file's extension, ".old" or ".removing".
  return hex == 8 && (i == name.size() || name[i] == '.') ? pid : -1;
}

}  // namespace

void SetOutputMarkerCommand(const std::string& command_line) { MarkerCommand() = command_line; }

fs::path TemporaryPathBeside(const fs::path& target, std::string_view suffix) {
  // Registered before anything is created: once an interrupt is removing this run's staging it
  // holds the lock until the process ends, so no writer can recreate a staging folder.
  const fs::path temporary = StagingPathBeside(target, suffix);
  Register(temporary);
  std::error_code ec;
  const fs::path parent = target.has_parent_path() ? target.parent_path() : ".";
  fs::create_directories(parent, ec);
  if (ec) {
    Unregister(temporary);
    ThrowInputError("{}: cannot create folder {}: {}", target.string(), parent.string(), ec.message());
  }
  return temporary;
}

void MoveIntoPlace(const fs::path& temporary, const fs::path& target) {
  std::error_code ec;
  fs::rename(temporary, target, ec);
  if (ec) {
    const std::string reason = ec.message();
    fs::remove(temporary, ec);
    Unregister(temporary);
    ThrowInputError("{}: cannot replace the file: {}", target.string(), reason);
  }
  Unregister(temporary);
}

void WriteFileAtomic(const fs::path& path, std::string_view contents) {
  if (path.empty() || path.filename().empty()) ThrowInputError("\"{}\": expected a file name", path.string());
  const fs::path temp = TemporaryPathBeside(path);
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (!f) {
    Unregister(temp);
    ThrowInputError("{}: cannot write: {}", path.string(), std::strerror(errno));
  }
  const size_t written = std::fwrite(contents.data(), 1, contents.size(), f);
  const bool flushed = std::fflush(f) == 0 && fsync(fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (written != contents.size() || !flushed || !closed) {
    const std::string reason = std::strerror(errno);
    std::error_code ec;
    fs::remove(temp, ec);
    Unregister(temp);
    ThrowInputError("{}: write failed: {}", path.string(), reason);
  }
  MoveIntoPlace(temp, path);
}

void RequireReplaceableOutputFolder(const fs::path& target, std::string_view kind) {
  const fs::path t = NormalisedTarget(target, "output folder");
  const std::string why = WhyNotReplaceable(t, kind);
  if (!why.empty()) ThrowInputError("{}: {}", t.string(), why);
}

void ClaimWorkFolder(const fs::path& folder, std::string_view kind) {
  const fs::path f = NormalisedTarget(folder, "work folder");
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(f, ec);
  const bool fresh = status.type() == fs::file_type::not_found || (fs::is_directory(status) && fs::is_empty(f, ec));
  if (!fresh) {
    const std::optional<nlohmann::json> marker = fs::is_directory(status) ? ReadMarker(f) : std::nullopt;
    const bool ours = marker && marker->is_object() && marker->contains("kind") && (*marker)["kind"].is_string() &&
                      (*marker)["kind"].get<std::string>() == kind && marker->contains("files") &&
                      (*marker)["files"].is_null();
    if (!ours) {
      const std::string why = WhyNotReplaceable(f, kind);
      ThrowInputError("{}: {}", f.string(),
                      why.empty() ? fmt::format("is not a {} (its {} marker says otherwise); choose another folder",
                                                kind, kOutputMarkerName)
                                  : why);
    }
  }
  fs::create_directories(f, ec);
  if (ec) ThrowInputError("{}: cannot create the folder: {}", f.string(), ec.message());
  WriteFileAtomic(f / kOutputMarkerName, MarkerText(kind, std::nullopt));
}

void RequireOutputApartFromInputs(const NamedPath& output, const std::vector<NamedPath>& inputs) {
  if (output.path.empty()) ThrowInputError("{}: expected a path, got an empty one", output.name);
  std::error_code ec;
  // The folder the command writes (NormalisedTarget: `link/../cap` is ./cap), then canonical.
  const fs::path out = fs::weakly_canonical(fs::absolute(output.path).lexically_normal(), ec);
  if (ec) return;  // cannot be resolved: it cannot be any existing input either
  for (const NamedPath& input : inputs) {
    if (input.path.empty() || fs::symlink_status(input.path, ec).type() == fs::file_type::not_found) continue;
    const fs::path in = fs::canonical(fs::absolute(input.path), ec);
    if (ec) continue;
    const char* how = out == in             ? "is"
                      : IsInside(out, in)   ? "lies inside"
                      : IsInside(in, out)   ? "contains"
                                            : nullptr;
    if (!how) continue;
    ThrowInputError(
        "{} {}: {} the input {} ({}); an output is never an input, inside one or around one, so that writing it cannot "
        "destroy what it is made from. Choose another {}",
        output.name, output.path.string(), how, input.path.string(), input.name, output.name);
  }
}

StagingFolder::StagingFolder(fs::path target, std::string_view kind)
    : target_(NormalisedTarget(target, "output folder")), kind_(kind) {
  std::error_code ec;
  const fs::path parent = target_.has_parent_path() ? target_.parent_path() : ".";
  if (fs::is_directory(parent, ec)) RemoveStaleStagingBeside(target_);  // first: it may put a folder back
  RequireReplaceableOutputFolder(target_, kind_);
  fs::create_directories(parent, ec);
  if (ec) ThrowInputError("{}: cannot create folder {}: {}", target_.string(), parent.string(), ec.message());
  staging_ = StagingPathBeside(target_, "");
  fs::create_directory(staging_, ec);
  if (ec) ThrowInputError("{}: cannot write there: {}", target_.string(), ec.message());
  Register(staging_);
  // Marked from the start, so that a later run can tell this folder is lfd's staging if this
  // process dies without removing it (RemoveStaleStagingBeside).
  try {
    WriteFileAtomic(staging_ / kOutputMarkerName, MarkerText(kind_, std::vector<std::string>{}));
  } catch (...) {
    fs::remove_all(staging_, ec);
    Unregister(staging_);
    throw;
  }
}

StagingFolder::~StagingFolder() {
  if (!committed_ && !staging_.empty()) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
    Unregister(staging_);
  }
}

void StagingFolder::Commit() {
  // Checked again: the target may have appeared or been filled while the output was made.
  RequireReplaceableOutputFolder(target_, kind_);
  WriteFileAtomic(staging_ / kOutputMarkerName, MarkerText(kind_, ListTree(staging_)));
  std::error_code ec;
  fs::path old;
  // The old folder is moved aside as `STAGING.old` and never registered for an interrupt to
  // remove: an interrupt in between leaves it for the next run, which puts it back or removes
  // it only once it is checked (RemoveStaleStagingBeside).
  auto put_back = [&](const std::string& why) {
    std::error_code back;
    fs::rename(old, target_, back);
    if (back) {
      ThrowInputError("{}: {}; the previous folder could not be put back ({}) and is kept as {}", target_.string(),
                      why, back.message(), old.string());
    }
    ThrowInputError("{}: {}", target_.string(), why);
  };
  if (fs::exists(fs::symlink_status(target_, ec))) {
    old = staging_.string() + ".old";
    fs::rename(target_, old, ec);
    if (ec) ThrowInputError("{}: cannot replace the folder: {}", target_.string(), ec.message());
    // A file dropped in between the check and the rename is not lost: the old folder goes back.
    const std::string why = WhyNotReplaceable(old, kind_);
    if (!why.empty()) put_back(why);
  }
  fs::rename(staging_, target_, ec);
  if (ec) {
    const std::string reason = "cannot move the finished output into place: " + ec.message();
    if (!old.empty()) put_back(reason);
    ThrowInputError("{}: {}", target_.string(), reason);
  }
  committed_ = true;
  Unregister(staging_);
  if (!old.empty()) fs::remove_all(old, ec);
}

void RemoveActiveStaging() {
  std::lock_guard<std::mutex> lock(Active().mutex);
  RemoveActiveStagingLocked();
}

void RemoveActiveStagingAndHoldWriters() {
  Active().mutex.lock();  // never unlocked: the process ends next (interrupts.cc)
  RemoveActiveStagingLocked();
}


int RemoveStaleStagingBeside(const fs::path& target) {
  const fs::path t = NormalisedTarget(target, "output");
  const fs::path parent = t.has_parent_path() ? t.parent_path() : ".";
  const std::string prefix = StagingPrefix(t);
  int removed = 0;
  std::error_code ec;
  std::vector<fs::path> stale;
  for (auto it = fs::directory_iterator(parent, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const long pid = StagingPid(name, prefix);
    if (pid <= 0 || pid == getpid() || ProcessIsAlive(pid)) continue;
    std::error_code sec;
    const fs::file_status status = it->symlink_status(sec);
    if (fs::is_regular_file(status)) {
      stale.push_back(it->path());  // a temporary file of a target
      continue;
    }
    if (!fs::is_directory(status)) continue;
    const std::optional<nlohmann::json> marker = ReadMarker(it->path());
    if (name.ends_with(".old")) {
      // A previous output moved aside by a commit that never finished: back into place when
      // nothing stands there, removed only when it holds nothing but its listed files.
      if (!fs::exists(fs::symlink_status(t, sec))) {
        fs::rename(it->path(), t, sec);
        continue;
      }
      const bool kind_known = marker && marker->is_object() && (*marker)["kind"].is_string();
      if (kind_known && WhyNotReplaceable(it->path(), (*marker)["kind"].get<std::string>()).empty()) {
        stale.push_back(it->path());
      }
      continue;
    }
    // A staging folder: lfd's marker, or (an interrupt that raced a writer) folders only.
    bool holds_files = false;
    for (auto f = fs::recursive_directory_iterator(it->path(), sec); !sec && f != fs::recursive_directory_iterator();
         f.increment(sec)) {
      if (!f->is_directory(sec)) holds_files = true;
    }
    if (marker || (!sec && !holds_files)) stale.push_back(it->path());
  }
  for (const fs::path& path : stale) {
    fs::remove_all(path, ec);
    if (!ec) ++removed;
  }
  return removed;
}

}  // namespace lfd

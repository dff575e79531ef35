#pragma once
// Names read from files that become part of a path (camera names, layout entries): DESIGN.md
// "Reliability rules" — no path separator, not "." or "..", not empty, no control characters,
// unique — so that no file can make lfd write outside the folder it was asked to write.

#include <string>
#include <string_view>
#include <vector>

namespace lfd {

// Empty when `name` is safe as one path component; else why it is not.
std::string UnsafePathNameReason(std::string_view name);

// Throws InputError "<what>: "<name>" cannot name a file: <reason>".
void RequireSafePathName(std::string_view name, std::string_view what);

// Each name safe, and no two equal; `what` names the list (e.g. "rig.json: cameras"); the error
// names the offending entry by index.
void RequireUniqueSafePathNames(const std::vector<std::string>& names, std::string_view what);

}  // namespace lfd

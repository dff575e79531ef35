#pragma once
// What every fuzz target feeds, and what the regression test replays (tests/corpus/): the
// bytes of one input file handed to the project's own loader for that format. Bad input is
// an InputError, the expected answer to most fuzzed bytes, and is swallowed here; anything
// else — another exception, a crash, a sanitizer report, a hang — is a finding.

#include <string>
#include <string_view>
#include <vector>

namespace lfd::fuzz {

struct FuzzTarget {
  const char* name;  // the fuzz/<name>_fuzz.cc target and its corpus folders
  const char* what;  // the format, for docs and reports
  void (*feed)(std::string_view bytes);
};

// Every target, in the order of docs/reliability.md.
const std::vector<FuzzTarget>& FuzzTargets();

// Feeds `bytes` to the loader of target `name` (CHECK-fails on an unknown name). Returns true
// when the input was accepted, false when it was refused with an InputError.
bool Feed(std::string_view name, std::string_view bytes);

// A valid conversion table for the conversion_table target's geometry, written to `file`: its
// seed (binary, so it is made by the current code rather than kept in the repository).
void WriteConversionTableSeed(const std::string& file);

}  // namespace lfd::fuzz

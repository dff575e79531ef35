// Replays every seed (fuzz/corpus/<target>/) and every input fuzzing found (tests/corpus/<target>/)
// through the loader its target feeds: each must be accepted or refused with an InputError —
// no other exception, no crash, and under `make test-asan` no sanitizer report.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "fuzz/fuzz_inputs.h"
#include "lfd/util/testing.h"

namespace {

namespace fs = std::filesystem;

std::string Bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Replays a folder; returns {inputs, accepted}.
std::pair<int, int> Replay(const std::string& target, const fs::path& folder) {
  int inputs = 0, accepted = 0;
  if (!fs::exists(folder)) return {0, 0};
  for (const auto& e : fs::directory_iterator(folder)) {
    if (!e.is_regular_file() || e.path().filename() == "README.md") continue;
    SCOPED_TRACE(e.path().string());
    ++inputs;
    try {
      accepted += lfd::fuzz::Feed(target, Bytes(e.path())) ? 1 : 0;
    } catch (const std::exception& ex) {
      ADD_FAILURE() << target << ": " << e.path() << " raised " << ex.what() << " (replay: build-asan/fuzz/" << target
                    << "_fuzz " << e.path() << ")";
    }
  }
  return {inputs, accepted};
}

class FuzzRegression : public lfd::testing::TempDirTest {};

TEST_F(FuzzRegression, EverySeedAndFoundInputIsAcceptedOrRefusedCleanly) {
  const fs::path root(LFD_SOURCE_DIR);
  for (const lfd::fuzz::FuzzTarget& t : lfd::fuzz::FuzzTargets()) {
    SCOPED_TRACE(t.name);
    const auto [seeds, accepted] = Replay(t.name, root / "fuzz" / "corpus" / t.name);
    EXPECT_GT(seeds, 0) << "no seed corpus in fuzz/corpus/" << t.name;
    // The seeds must reach past the parser's first refusal, or the fuzzer starts blind.
    EXPECT_GT(accepted, 0) << "no seed of " << t.name << " is accepted";
    Replay(t.name, root / "tests" / "corpus" / t.name);
  }
}

TEST_F(FuzzRegression, TheConversionTableSeedIsAcceptedAndDamageIsRefused) {
  const std::string file = (dir_ / "seed.lfdct").string();
  lfd::fuzz::WriteConversionTableSeed(file);
  const std::string bytes = Bytes(file);
  EXPECT_TRUE(lfd::fuzz::Feed("conversion_table", bytes));
  EXPECT_FALSE(lfd::fuzz::Feed("conversion_table", bytes.substr(0, bytes.size() / 2)));
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x40;
  EXPECT_FALSE(lfd::fuzz::Feed("conversion_table", flipped));
}

}  // namespace

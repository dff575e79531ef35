#include "lfd/util/progress.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace lfd {
namespace {

std::string Capture(ProgressReporter::Style style, int total, int step) {
  std::FILE* f = std::tmpfile();
  {
    ProgressReporter progress("work", total, style, f);
    for (int i = 0; i < total; i += step) progress.Advance(step);
  }
  std::rewind(f);
  std::string out;
  char buf[256];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  std::fclose(f);
  return out;
}

TEST(ProgressReporter, LinesModePrintsOneLinePerTenPercent) {
  const std::string out = Capture(ProgressReporter::Style::kLines, 1000, 1);
  int lines = 0;
  for (char c : out) lines += c == '\n';
  EXPECT_EQ(lines, 10) << out;
  EXPECT_NE(out.find("work:  10%"), std::string::npos) << out;
  EXPECT_NE(out.find("work: 100%"), std::string::npos) << out;
}

TEST(ProgressReporter, BarModeEndsWithFullBar) {
  const std::string out = Capture(ProgressReporter::Style::kBar, 50, 5);
  EXPECT_NE(out.find("100%"), std::string::npos);
  EXPECT_EQ(out.back(), '\n');
}

TEST(ProgressReporter, SilentPrintsNothing) {
  EXPECT_TRUE(Capture(ProgressReporter::Style::kSilent, 10, 1).empty());
}

}  // namespace
}  // namespace lfd

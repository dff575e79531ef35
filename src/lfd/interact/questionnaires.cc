#include "lfd/interact/questionnaires.h"

#include <algorithm>
#include <set>

#include <fmt/format.h>

namespace lfd {
namespace {

int TlxIndex(const JsonValue& name) {
  const std::string s = name.AsString();
  for (size_t k = 0; k < kTlxScales.size(); ++k) {
    if (s == kTlxScales[k]) return static_cast<int>(k);
  }
  name.Fail("one of mental, physical, temporal, performance, effort, frustration");
}

// 1-based UEQ items whose positive pole is on the left, and each scale's items.
constexpr std::array<int, 13> kReversed = {3, 4, 5, 9, 10, 12, 17, 18, 19, 21, 23, 24, 25};
const std::array<std::vector<int>, 6> kUeqItems = {std::vector<int>{1, 12, 14, 16, 24, 25}, {2, 4, 13, 21}, {9, 20, 22, 23},
                                                   {8, 11, 17, 19}, {5, 6, 7, 18}, {3, 10, 15, 26}};

}  // namespace

TlxScore ScoreTlx(const JsonValue& answers) {
  answers.ExpectOnlyKeys({"ratings", "pairs"});
  TlxScore s;
  const JsonValue ratings = answers.Get("ratings");
  ratings.ExpectOnlyKeys(std::vector<std::string_view>(kTlxScales.begin(), kTlxScales.end()));
  for (size_t k = 0; k < kTlxScales.size(); ++k) {
    const JsonValue r = ratings.Get(kTlxScales[k]);
    const double v = r.AsDouble();
    if (v < 0 || v > 100) r.Fail("a rating within 0…100");
    s.ratings[k] = v;
  }
  const JsonValue pairs = answers.Get("pairs");
  if (pairs.Size() != 15) pairs.Fail("the 15 pairwise comparisons of the six subscales");
  std::set<std::pair<int, int>> seen;
  for (const JsonValue& p : pairs.Elements()) {
    p.ExpectOnlyKeys({"pair", "chose"});
    const JsonValue pair = p.Get("pair");
    if (pair.Size() != 2) pair.Fail("two subscales");
    const int a = TlxIndex(pair.At(0)), b = TlxIndex(pair.At(1));
    if (a == b) pair.Fail("two different subscales");
    if (!seen.insert({std::min(a, b), std::max(a, b)}).second) pair.FailMessage("this pair is compared twice");
    const int chose = TlxIndex(p.Get("chose"));
    if (chose != a && chose != b) p.Get("chose").Fail(fmt::format("{} or {}", kTlxScales[static_cast<size_t>(a)], kTlxScales[static_cast<size_t>(b)]));
    ++s.weights[static_cast<size_t>(chose)];
  }
  for (size_t k = 0; k < 6; ++k) {
    s.weighted += s.ratings[k] * s.weights[k] / 15.0;
    s.raw += s.ratings[k] / 6.0;
  }
  return s;
}

UeqScore ScoreUeq(const JsonValue& items) {
  if (items.Size() != 26) items.Fail("the 26 UEQ items, each 1…7");
  std::array<double, 27> value{};
  for (int i = 1; i <= 26; ++i) {
    const JsonValue item = items.At(static_cast<size_t>(i - 1));
    const int v = item.AsInt();
    if (v < 1 || v > 7) item.Fail("an answer within 1…7");
    const bool reversed = std::find(kReversed.begin(), kReversed.end(), i) != kReversed.end();
    value[static_cast<size_t>(i)] = reversed ? 4.0 - v : v - 4.0;
  }
  UeqScore s;
  for (size_t k = 0; k < 6; ++k) {
    double sum = 0;
    for (const int i : kUeqItems[k]) sum += value[static_cast<size_t>(i)];
    s.scales[k] = sum / static_cast<double>(kUeqItems[k].size());
  }
  return s;
}

ParticipantAnswers ReadParticipantAnswers(const JsonValue& file) {
  file.ExpectOnlyKeys({"format", "version", "participant", "conditions"});
  if (file.Get("format").AsString() != "lfd-touch-answers") file.Get("format").Fail("\"lfd-touch-answers\"");
  if (file.Get("version").AsInt() != 1) file.Get("version").Fail("1");
  ParticipantAnswers a;
  a.participant = file.Get("participant").AsPositiveInt();
  const JsonValue c = file.Get("conditions");
  c.ExpectOnlyKeys({"2D", "3D"});
  for (const char* name : {"2D", "3D"}) {
    const JsonValue cond = c.Get(name);
    cond.ExpectOnlyKeys({"tlx", "ueq"});
    const bool two = std::string(name) == "2D";
    (two ? a.tlx_2d : a.tlx_3d) = ScoreTlx(cond.Get("tlx"));
    (two ? a.ueq_2d : a.ueq_3d) = ScoreUeq(cond.Get("ueq"));
  }
  return a;
}

}  // namespace lfd

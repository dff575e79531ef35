#include "lfd/interact/touch_study.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "lfd/display/display_json.h"
#include "lfd/interact/questionnaires.h"
#include "lfd/interact/study_statistics.h"
#include "lfd/interact/touch_study_report.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

const Display& Desk() {
  static const Display d = LoadDisplayPreset("desk");
  return d;
}

TEST(StudyStatistics, TheTDistributionAndTheTTest) {
  // The thesis' own figures (5.4.2): t(22) = 2.521 → p = 0.019; t(22) = −0.452 → p = 0.655.
  EXPECT_NEAR(StudentTwoSidedP(2.521, 22), 0.019, 0.0006);
  EXPECT_NEAR(StudentTwoSidedP(-0.452, 22), 0.655, 0.001);
  EXPECT_NEAR(StudentTwoSidedP(0.0, 5), 1.0, 1e-12);
  EXPECT_NEAR(StudentTwoSidedP(12.706, 1), 0.05, 1e-4);  // the 97.5% quantile of t(1)
  EXPECT_NEAR(RegularizedIncompleteBeta(0.5, 2, 3), 11.0 / 16.0, 1e-12);
  EXPECT_NEAR(RegularizedIncompleteBeta(0.3, 1, 1), 0.3, 1e-12);
  EXPECT_NEAR(RegularizedIncompleteBeta(0.9, 3, 0.5), 1 - RegularizedIncompleteBeta(0.1, 0.5, 3), 1e-12);
  // a: mean 3, var 2.5; b: mean 4.6, var 7.3; pooled 4.9; t = −1.6 / √(4.9 · 0.4).
  const TTest t = StudentTTest({1, 2, 3, 4, 5}, {2, 3, 4, 5, 9});
  EXPECT_NEAR(t.t, -1.6 / std::sqrt(4.9 * 0.4), 1e-12);
  EXPECT_EQ(t.df, 8);
  EXPECT_GT(t.p, 0.28);
  EXPECT_LT(t.p, 0.29);
  EXPECT_THROW(StudentTTest({1}, {1, 2}), InputError);
  EXPECT_THROW(StudentTTest({1, 1}, {2, 2}), InputError);
  const BoxSummary b = Summarize({9, 1, 2, 3, 4, 5, 6, 7, 8, 40});
  EXPECT_DOUBLE_EQ(b.median, 5.5);
  EXPECT_DOUBLE_EQ(b.q1, 3.25);
  EXPECT_DOUBLE_EQ(b.q3, 7.75);
  EXPECT_EQ(b.outliers, std::vector<double>{40});
  EXPECT_DOUBLE_EQ(b.high_whisker, 9);
}

nlohmann::json Tlx(double rating, const std::string& favourite) {
  nlohmann::json ratings = nlohmann::json::object(), pairs = nlohmann::json::array();
  for (const char* k : kTlxScales) ratings[k] = rating;
  for (size_t a = 0; a < 6; ++a) {
    for (size_t b = a + 1; b < 6; ++b) {
      const bool fav = kTlxScales[b] == favourite;
      pairs.push_back({{"pair", {kTlxScales[a], kTlxScales[b]}}, {"chose", fav ? kTlxScales[b] : kTlxScales[a]}});
    }
  }
  return {{"ratings", ratings}, {"pairs", pairs}};
}

TEST(Questionnaires, TlxWeightsByThePairwiseChoices) {
  nlohmann::json j = Tlx(50, "effort");
  j["ratings"]["effort"] = 90;
  const TlxScore s = ScoreTlx(JsonValue::Parse(j.dump(), "tlx"));
  EXPECT_EQ(s.weights[4], 5);  // effort chosen in each of its five comparisons
  int total = 0;
  for (const int w : s.weights) total += w;
  EXPECT_EQ(total, 15);
  // mental wins its other 4 pairs (listed first), physical 3, temporal 2, performance 1, frustration 0.
  EXPECT_NEAR(s.weighted, (50 * 4 + 50 * 3 + 50 * 2 + 50 * 1 + 90 * 5) / 15.0, 1e-12);
  EXPECT_NEAR(s.raw, (5 * 50 + 90) / 6.0, 1e-12);
  const auto refused = [](nlohmann::json bad, const std::string& says) {
    try {
      ScoreTlx(JsonValue::Parse(bad.dump(), "tlx.json"));
      ADD_FAILURE() << "accepted " << bad.dump();
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(says)) << bad.dump();
    }
  };
  nlohmann::json bad = Tlx(50, "effort");
  bad["ratings"]["mental"] = 120;
  refused(bad, "ratings.mental");
  bad = Tlx(50, "effort");
  bad["ratings"].erase("frustration");
  refused(bad, "frustration");
  bad = Tlx(50, "effort");
  bad["pairs"].erase(0);
  refused(bad, "15 pairwise");
  bad = Tlx(50, "effort");
  bad["pairs"][1] = bad["pairs"][0];
  refused(bad, "compared twice");
  bad = Tlx(50, "effort");
  bad["pairs"][0]["chose"] = "effort";
  refused(bad, "chose");
  bad = Tlx(50, "effort");
  bad["pairs"][0]["pair"][1] = "boredom";
  refused(bad, "one of mental");
}

TEST(Questionnaires, UeqReversesTheLeftPositiveItems) {
  const std::vector<int> reversed = {3, 4, 5, 9, 10, 12, 17, 18, 19, 21, 23, 24, 25};
  nlohmann::json best = nlohmann::json::array(), sevens = nlohmann::json::array();
  for (int i = 1; i <= 26; ++i) {
    best.push_back(std::find(reversed.begin(), reversed.end(), i) != reversed.end() ? 1 : 7);
    sevens.push_back(7);
  }
  for (const double v : ScoreUeq(JsonValue::Parse(best.dump(), "ueq")).scales) EXPECT_DOUBLE_EQ(v, 3.0);
  const UeqScore s = ScoreUeq(JsonValue::Parse(sevens.dump(), "ueq"));
  EXPECT_DOUBLE_EQ(s.scales[0], 0.0);  // attractiveness: 3 items each way
  EXPECT_DOUBLE_EQ(s.scales[5], 0.0);  // novelty: 3 and 10 reversed, 15 and 26 not
  EXPECT_DOUBLE_EQ(s.scales[2], 0.0);  // efficiency: 9, 23 reversed; 20, 22 not
  EXPECT_DOUBLE_EQ(s.scales[4], 0.0);  // stimulation: 5, 18 reversed; 6, 7 not
  sevens.erase(0);
  EXPECT_THROW(ScoreUeq(JsonValue::Parse(sevens.dump(), "ueq")), InputError);
  best[4] = 8;
  try {
    ScoreUeq(JsonValue::Parse(best.dump(), "ueq.json"));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("[4]"));
  }
  // A simulated participant's answer file reads back.
  const ParticipantAnswers a = ReadParticipantAnswers(JsonValue::Parse(SimulateAnswers(3, 1).dump(), "answers.json"));
  EXPECT_EQ(a.participant, 3);
  EXPECT_GT(a.tlx_2d.weighted, 0);
}

TEST(TouchStudy, PlansTwoConditionsInRandomOrderWithSeparatedTiles) {
  TouchStudyOptions o;
  int three_first = 0;
  for (int p = 1; p <= 12; ++p) {
    const std::vector<PlannedTrial> plan = PlanTouchSession(p, Desk(), o, 1);
    ASSERT_EQ(plan.size(), 22u);
    three_first += plan[0].condition == TouchCondition::k3D;
    for (const PlannedTrial& t : plan) {
      EXPECT_EQ(t.condition, plan[t.order * 11].condition);
      for (size_t i = 0; i < 3; ++i) {
        const Eigen::Vector3d& c = t.tiles.tiles[i];
        EXPECT_LE(std::abs(c.x()), 200 - 30 + 1e-9);
        EXPECT_LE(std::abs(c.y()), 112.5 - 30 + 1e-9);
        if (t.condition == TouchCondition::k2D) {
          EXPECT_EQ(c.z(), 0.0);
        }
        if (t.condition == TouchCondition::k3D) {
          EXPECT_TRUE(c.z() >= 0 && c.z() <= 70);
        }
        for (size_t j = 0; j < i; ++j) EXPECT_GE((c - t.tiles.tiles[j]).head<2>().norm(), 70 - 1e-9);
      }
    }
    EXPECT_EQ(PlanTouchSession(p, Desk(), o, 1)[5].tiles.tiles[1], plan[5].tiles.tiles[1]);  // deterministic
  }
  EXPECT_GT(three_first, 2);
  EXPECT_LT(three_first, 10);
}

// The measurement itself: a hand that goes to a grey tile, then the red one.
TEST(TouchStudy, ASessionTimesEachTrialFromAppearanceToTheTouch) {
  TouchStudyOptions o;
  o.trials_per_condition = 1;
  std::vector<PlannedTrial> plan = PlanTouchSession(1, Desk(), o, 1);
  const Affine34 leap = DefaultDisplayFromLeap(Desk());
  TouchSession session(Desk(), plan, leap, o);
  const TouchTrial& first = plan[0].tiles;
  const int grey = (first.target + 1) % 3;
  const auto palm_at = [&](const Eigen::Vector3d& display_tip) {
    return Eigen::Vector3d(display_tip - leap.col(3) + Eigen::Vector3d(0, 0, 2.5 + 80));  // the face, the finger's length
  };
  HandScript s;
  HandKey k;
  k.palm = palm_at(Eigen::Vector3d(0, -50, 150));
  s.keys.push_back(k);
  k.t = 0.5;
  s.keys.push_back(k);
  k.t = 1.0;
  k.palm = palm_at(first.tiles[static_cast<size_t>(grey)]);
  s.keys.push_back(k);
  k.t = 1.8;
  s.keys.push_back(k);
  k.t = 2.3;
  k.palm = palm_at(first.tiles[static_cast<size_t>(first.target)]);
  s.keys.push_back(k);
  k.t = 3.5;
  s.keys.push_back(k);
  for (const LeapFrame& f : SynthesizeHands({s})) session.Update(f);
  ASSERT_EQ(session.results().size(), 1u);  // the second trial comes pause_s after the touch; the frames end first
  const TrialResult& r = session.results()[0];
  EXPECT_EQ(r.wrong_touches, 1);
  // Inside the target's sphere (15.2 mm) some 0.1 s before 2.3 s, then the 0.5 s dwell.
  EXPECT_GT(r.completion_s, 2.55);
  EXPECT_LT(r.completion_s, 2.85);
  EXPECT_EQ(session.current(), nullptr);
  // No hand at all: the trial times out.
  TouchStudyOptions quick = o;
  quick.timeout_s = 1.0;
  TouchSession idle(Desk(), plan, leap, quick);
  LeapFrame empty;
  for (int i = 0; i <= 400; ++i) {
    empty.id = i + 1;
    empty.timestamp_us = i * 10000;
    idle.Update(empty);
  }
  EXPECT_TRUE(idle.done());
  ASSERT_EQ(idle.results().size(), 2u);
  EXPECT_EQ(idle.results()[0].completion_s, -1.0);
}

TEST(TouchStudy, SimulatedParticipantsFinishEveryTrialAndThirdDimensionCostsTime) {
  TouchStudyOptions o;
  const Affine34 leap = DefaultDisplayFromLeap(Desk());
  std::vector<TrialResult> trials;
  std::vector<ParticipantAnswers> answers;
  for (int p = 1; p <= 12; ++p) {
    const std::vector<PlannedTrial> plan = PlanTouchSession(p, Desk(), o, 1);
    const std::vector<LeapFrame> frames = SimulateTouchSession(plan, Desk(), leap, o, {}, 1000 + p);
    TouchSession session(Desk(), plan, leap, o);
    for (const LeapFrame& f : frames) session.Update(f);
    ASSERT_TRUE(session.done()) << "participant " << p;
    for (const TrialResult& r : session.results()) EXPECT_GT(r.completion_s, 0.5) << "participant " << p;  // the dwell
    trials.insert(trials.end(), session.results().begin(), session.results().end());
    answers.push_back(ReadParticipantAnswers(JsonValue::Parse(SimulateAnswers(p, 1).dump(), "answers")));
  }
  const TouchStudySummary s = SummarizeTouchStudy(trials, answers);
  EXPECT_EQ(s.completed_2d, 132);
  EXPECT_EQ(s.completed_3d, 132);
  EXPECT_GT(s.times_3d.mean, s.times_2d.mean);
  EXPECT_GT(s.time.t, 0);
  EXPECT_EQ(s.time.df, 22);
  EXPECT_TRUE(s.has_answers);
  EXPECT_EQ(s.tlx.df, 22);
  // Answers of a participant without trials are refused.
  answers.push_back(answers.back());
  answers.back().participant = 99;
  EXPECT_THROW(SummarizeTouchStudy(trials, answers), InputError);
}

}  // namespace
}  // namespace lfd

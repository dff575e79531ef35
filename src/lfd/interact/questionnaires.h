#pragma once
// The direct-touch study's questionnaires (thesis 5.4.2), scored from answer files.
//
// NASA-TLX (weighted): six subscales rated 0–100 and the 15 pairwise comparisons between
// them; a subscale's weight is how often it was chosen (0–5, summing to 15); the workload is
// Σ rating × weight / 15.
//
// UEQ: 26 bipolar items rated 1–7; items whose positive pole is on the left (3, 4, 5, 9, 10,
// 12, 17, 18, 19, 21, 23, 24, 25) are reversed; every item maps to −3…+3 and the six scales are
// the means of their items (Attractiveness 1 12 14 16 24 25; Perspicuity 2 4 13 21; Efficiency
// 9 20 22 23; Dependability 8 11 17 19; Stimulation 5 6 7 18; Novelty 3 10 15 26).

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfd/util/json.h"

namespace lfd {

inline constexpr std::array<const char*, 6> kTlxScales = {"mental", "physical", "temporal", "performance", "effort", "frustration"};
inline constexpr std::array<const char*, 6> kUeqScales = {"attractiveness", "perspicuity", "efficiency",
                                                          "dependability",  "stimulation", "novelty"};

struct TlxScore {
  std::array<double, 6> ratings{};  // 0–100
  std::array<int, 6> weights{};     // times chosen in the 15 comparisons
  double weighted = 0.0;            // Σ rating × weight / 15
  double raw = 0.0;                 // the unweighted mean of the ratings
};

// {"ratings": {"mental": 0…100, …all six}, "pairs": [{"pair": [A, B], "chose": A or B}, …all 15 pairs once]}.
// InputError naming the field.
TlxScore ScoreTlx(const JsonValue& answers);

struct UeqScore {
  std::array<double, 6> scales{};  // −3…+3, in kUeqScales order
};
// A list of 26 integers 1…7, item order of the UEQ. InputError naming the item.
UeqScore ScoreUeq(const JsonValue& items);

// Answer files as the study writes them for simulated participants and reads for real ones:
// {"format": "lfd-touch-answers", "version": 1, "participant": N,
//  "conditions": {"2D": {"tlx": {…}, "ueq": […]}, "3D": {…}}}.
struct ParticipantAnswers {
  int participant = 0;
  TlxScore tlx_2d, tlx_3d;
  UeqScore ueq_2d, ueq_3d;
};
ParticipantAnswers ReadParticipantAnswers(const JsonValue& file);

}  // namespace lfd

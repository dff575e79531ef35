#pragma once
// The direct-touch study's analysis and outputs (thesis 5.4.2): per participant the mean
// completion time in each condition, workload (NASA-TLX) and user experience (UEQ); Student's
// t-tests between the conditions on those per-participant values (the thesis' t(22) with 12
// participants); CSV files, a JSON summary, a Markdown report and a box plot of completion times.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "lfd/interact/questionnaires.h"
#include "lfd/interact/study_statistics.h"
#include "lfd/interact/touch_study.h"

namespace lfd {

struct ParticipantSummary {
  int participant = 0;
  std::string first_condition;              // "2D" or "3D"
  double mean_2d_s = 0.0, mean_3d_s = 0.0;  // over completed trials
  int unfinished = 0, wrong_touches = 0;
  bool has_answers = false;
  ParticipantAnswers answers;
};

struct TouchStudySummary {
  std::vector<ParticipantSummary> participants;
  BoxSummary times_2d, times_3d;  // every completed trial
  int completed_2d = 0, completed_3d = 0, trials_2d = 0, trials_3d = 0;
  TTest time;                     // per-participant means, 3D against 2D
  bool has_answers = false;
  TTest tlx;                                  // weighted workload, 3D against 2D
  std::array<TTest, 6> ueq{};                 // per scale, 3D against 2D
  nlohmann::json ToJson() const;
};

// answers: empty, or one per participant of the trials (any order).
TouchStudySummary SummarizeTouchStudy(const std::vector<TrialResult>& trials, const std::vector<ParticipantAnswers>& answers);

// trials.csv: one row per trial (participant, order, condition, trial, target and its centre,
// appeared_s, completion_s — empty when unfinished — and wrong_touches).
void WriteTouchTrials(const std::filesystem::path& file, const std::vector<TrialResult>& trials);

// Into `folder`: trials.csv, participants.csv, summary.json, report.md, completion_times.png.
void WriteTouchStudy(const std::filesystem::path& folder, const std::vector<TrialResult>& trials, const TouchStudySummary& summary,
                     const std::string& how);

// A box plot (median, quartile box, 1.5-IQR whiskers, outliers as dots) of named samples.
cv::Mat DrawBoxPlot(const std::vector<std::string>& names, const std::vector<BoxSummary>& boxes, const std::string& y_label);

}  // namespace lfd

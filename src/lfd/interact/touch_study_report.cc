#include "lfd/interact/touch_study_report.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "lfd/util/error.h"
#include "lfd/util/output_files.h"
#include "lfd/util/image_io.h"
#include "lfd/util/json.h"

namespace lfd {
namespace {

std::string Significance(const TTest& t) {
  return fmt::format("t({:.0f}) = {:.3f}, p = {:.3f}{}", t.df, t.t, t.p, t.p < 0.05 ? " (significant at 0.05)" : "");
}

nlohmann::json TestJson(const TTest& t) { return {{"t", t.t}, {"df", t.df}, {"p", t.p}}; }

}  // namespace

TouchStudySummary SummarizeTouchStudy(const std::vector<TrialResult>& trials, const std::vector<ParticipantAnswers>& answers) {
  LFD_REQUIRE(!trials.empty(), "touch study: no trials to summarise");
  std::map<int, ParticipantSummary> by;
  std::map<int, std::array<std::vector<double>, 2>> times;
  std::vector<double> all[2];
  int shown[2] = {0, 0};
  for (const TrialResult& r : trials) {
    ParticipantSummary& p = by[r.trial.participant];
    p.participant = r.trial.participant;
    if (r.trial.order == 0) p.first_condition = TouchConditionName(r.trial.condition);
    p.wrong_touches += r.wrong_touches;
    ++shown[static_cast<int>(r.trial.condition)];
    if (r.completion_s < 0) {
      ++p.unfinished;
      continue;
    }
    const int c = static_cast<int>(r.trial.condition);
    times[p.participant][static_cast<size_t>(c)].push_back(r.completion_s);
    all[c].push_back(r.completion_s);
  }
  LFD_REQUIRE(!all[0].empty() && !all[1].empty(), "touch study: no completed trial in {}", all[0].empty() ? "2D" : "3D");
  TouchStudySummary s;
  std::vector<double> mean[2];
  for (auto& [id, p] : by) {
    for (int c = 0; c < 2; ++c) {
      const auto& v = times[id][static_cast<size_t>(c)];
      LFD_REQUIRE(!v.empty(), "touch study: participant {} completed no {} trial", id, c == 0 ? "2D" : "3D");
      double sum = 0;
      for (const double x : v) sum += x;
      (c == 0 ? p.mean_2d_s : p.mean_3d_s) = sum / static_cast<double>(v.size());
    }
    mean[0].push_back(p.mean_2d_s);
    mean[1].push_back(p.mean_3d_s);
  }
  s.trials_2d = shown[0];
  s.trials_3d = shown[1];
  s.completed_2d = static_cast<int>(all[0].size());
  s.completed_3d = static_cast<int>(all[1].size());
  s.times_2d = Summarize(all[0]);
  s.times_3d = Summarize(all[1]);
  s.time = StudentTTest(mean[1], mean[0]);
  for (const ParticipantAnswers& a : answers) {
    auto it = by.find(a.participant);
    LFD_REQUIRE(it != by.end(), "touch study: answers of participant {}, who has no trials", a.participant);
    it->second.has_answers = true;
    it->second.answers = a;
  }
  for (auto& [id, p] : by) s.participants.push_back(p);
  if (!answers.empty()) {
    std::vector<double> tlx[2], ueq[6][2];
    for (const ParticipantSummary& p : s.participants) {
      LFD_REQUIRE(p.has_answers, "touch study: participant {} has no answers (give every participant's or none)", p.participant);
      tlx[0].push_back(p.answers.tlx_2d.weighted);
      tlx[1].push_back(p.answers.tlx_3d.weighted);
      for (size_t k = 0; k < 6; ++k) {
        ueq[k][0].push_back(p.answers.ueq_2d.scales[k]);
        ueq[k][1].push_back(p.answers.ueq_3d.scales[k]);
      }
    }
    s.has_answers = true;
    s.tlx = StudentTTest(tlx[1], tlx[0]);
    for (size_t k = 0; k < 6; ++k) s.ueq[k] = StudentTTest(ueq[k][1], ueq[k][0]);
  }
  return s;
}

nlohmann::json TouchStudySummary::ToJson() const {
  const auto box = [](const BoxSummary& b) {
    return nlohmann::json{{"mean", b.mean}, {"sd", b.sd}, {"median", b.median}, {"q1", b.q1}, {"q3", b.q3}, {"min", b.min}, {"max", b.max}};
  };
  nlohmann::json j = {{"participants", participants.size()},
                      {"trials", {{"2D", trials_2d}, {"3D", trials_3d}}},
                      {"completed", {{"2D", completed_2d}, {"3D", completed_3d}}},
                      {"completion_s", {{"2D", box(times_2d)}, {"3D", box(times_3d)}}},
                      {"time_t_test", TestJson(time)}};
  if (has_answers) {
    j["tlx_t_test"] = TestJson(tlx);
    for (size_t k = 0; k < 6; ++k) j["ueq_t_tests"][kUeqScales[k]] = TestJson(ueq[k]);
  }
  return j;
}

cv::Mat DrawBoxPlot(const std::vector<std::string>& names, const std::vector<BoxSummary>& boxes, const std::string& y_label) {
  LFD_REQUIRE(!boxes.empty() && names.size() == boxes.size(), "box plot: expected one name a box");
  const int w = 640, h = 420, left = 70, right = 20, top = 30, bottom = 50;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  double hi = 0;
  for (const BoxSummary& b : boxes) hi = std::max(hi, b.max);
  const double step = hi <= 2 ? 0.25 : hi <= 5 ? 0.5 : hi <= 10 ? 1 : 2;
  hi = std::ceil(hi / step) * step;
  const auto y_of = [&](double v) { return static_cast<int>(std::lround(top + (h - top - bottom) * (1 - v / hi))); };
  const cv::Scalar ink(40, 40, 40), grid(225, 225, 225);
  for (double v = 0; v <= hi + 1e-9; v += step) {
    cv::line(img, {left, y_of(v)}, {w - right, y_of(v)}, grid, 1);
    cv::putText(img, fmt::format("{:g}", v), {8, y_of(v) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  }
  cv::line(img, {left, top}, {left, h - bottom}, ink, 1);
  cv::putText(img, y_label, {left, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
  const int slot = (w - left - right) / static_cast<int>(boxes.size());
  const std::array<cv::Scalar, 2> fills = {cv::Scalar(230, 190, 140), cv::Scalar(140, 170, 240)};
  for (size_t i = 0; i < boxes.size(); ++i) {
    const BoxSummary& b = boxes[i];
    const int cx = left + slot * static_cast<int>(i) + slot / 2, half = slot / 5;
    cv::line(img, {cx, y_of(b.low_whisker)}, {cx, y_of(b.q1)}, ink, 1, cv::LINE_AA);
    cv::line(img, {cx, y_of(b.q3)}, {cx, y_of(b.high_whisker)}, ink, 1, cv::LINE_AA);
    for (const double whisker : {b.low_whisker, b.high_whisker}) cv::line(img, {cx - half / 2, y_of(whisker)}, {cx + half / 2, y_of(whisker)}, ink, 1);
    cv::rectangle(img, cv::Point(cx - half, y_of(b.q3)), cv::Point(cx + half, y_of(b.q1)), fills[i % 2], cv::FILLED);
    cv::rectangle(img, cv::Point(cx - half, y_of(b.q3)), cv::Point(cx + half, y_of(b.q1)), ink, 1);
    cv::line(img, {cx - half, y_of(b.median)}, {cx + half, y_of(b.median)}, ink, 2);
    cv::drawMarker(img, {cx, y_of(b.mean)}, ink, cv::MARKER_CROSS, 8, 1);
    for (const double o : b.outliers) cv::circle(img, {cx, y_of(o)}, 3, ink, 1, cv::LINE_AA);
    const cv::Size size = cv::getTextSize(names[i], cv::FONT_HERSHEY_SIMPLEX, 0.55, 1, nullptr);
    cv::putText(img, names[i], {cx - size.width / 2, h - bottom + 25}, cv::FONT_HERSHEY_SIMPLEX, 0.55, ink, 1, cv::LINE_AA);
  }
  return img;
}

void WriteTouchTrials(const std::filesystem::path& file, const std::vector<TrialResult>& trials) {
  std::string csv = "participant,order,condition,trial,target,target_x_mm,target_y_mm,target_z_mm,appeared_s,completion_s,wrong_touches\n";
  for (const TrialResult& r : trials) {
    const Eigen::Vector3d& t = r.trial.tiles.tiles[static_cast<size_t>(r.trial.tiles.target)];
    csv += fmt::format("{},{},{},{},{},{:.1f},{:.1f},{:.1f},{:.3f},{},{}\n", r.trial.participant, r.trial.order,
                       TouchConditionName(r.trial.condition), r.trial.index, r.trial.tiles.target, t.x(), t.y(), t.z(), r.appeared_s,
                       r.completion_s < 0 ? std::string("") : fmt::format("{:.3f}", r.completion_s), r.wrong_touches);
  }
  WriteFileAtomic(file, csv);
}

void WriteTouchStudy(const std::filesystem::path& folder, const std::vector<TrialResult>& trials, const TouchStudySummary& s,
                     const std::string& how) {
  WriteTouchTrials(folder / "trials.csv", trials);
  std::string pcsv = "participant,first_condition,mean_2d_s,mean_3d_s,unfinished,wrong_touches";
  if (s.has_answers) {
    pcsv += ",tlx_2d,tlx_3d";
    for (const char* k : kUeqScales) pcsv += fmt::format(",ueq_{}_2d,ueq_{}_3d", k, k);
  }
  pcsv += "\n";
  for (const ParticipantSummary& p : s.participants) {
    pcsv += fmt::format("{},{},{:.3f},{:.3f},{},{}", p.participant, p.first_condition, p.mean_2d_s, p.mean_3d_s, p.unfinished, p.wrong_touches);
    if (s.has_answers) {
      pcsv += fmt::format(",{:.2f},{:.2f}", p.answers.tlx_2d.weighted, p.answers.tlx_3d.weighted);
      for (size_t k = 0; k < 6; ++k) pcsv += fmt::format(",{:.3f},{:.3f}", p.answers.ueq_2d.scales[k], p.answers.ueq_3d.scales[k]);
    }
    pcsv += "\n";
  }
  WriteFileAtomic(folder / "participants.csv", pcsv);
  WriteJsonFile(folder / "summary.json", s.ToJson());
  WritePng(folder / "completion_times.png",
           DrawBoxPlot({fmt::format("2D ({} trials)", s.completed_2d), fmt::format("3D ({} trials)", s.completed_3d)}, {s.times_2d, s.times_3d},
                       "completion time (s), every trial"));
  std::string md = fmt::format(
      "# Direct-touch study (thesis 5.4.2)\n\n{}\n\n{} participants, 2D (tiles at the screen plane) and 3D (0–70 mm in front), "
      "conditions in random order per participant; completion time from the tiles' appearance to the touch of the red tile "
      "(inside its sphere of confusion + 15 mm for 0.5 s).\n\n"
      "| condition | trials completed | mean (s) | sd (s) | median (s) |\n|---|---|---|---|---|\n"
      "| 2D | {} of {} | {:.2f} | {:.2f} | {:.2f} |\n| 3D | {} of {} | {:.2f} | {:.2f} | {:.2f} |\n\n"
      "Completion time, per-participant means, 3D against 2D: {} (thesis: t(22) = 2.521, p = 0.019).\n\n"
      "![completion times](completion_times.png)\n",
      how, s.participants.size(), s.completed_2d, s.trials_2d, s.times_2d.mean, s.times_2d.sd, s.times_2d.median, s.completed_3d,
      s.trials_3d, s.times_3d.mean, s.times_3d.sd, s.times_3d.median, Significance(s.time));
  if (s.has_answers) {
    md += fmt::format("\nWorkload (weighted NASA-TLX), 3D against 2D: {} (thesis: t(22) = −0.452, p = 0.655).\n\n", Significance(s.tlx));
    md += "| UEQ scale | 3D against 2D |\n|---|---|\n";
    for (size_t k = 0; k < 6; ++k) md += fmt::format("| {} | {} |\n", kUeqScales[k], Significance(s.ueq[k]));
  }
  WriteFileAtomic(folder / "report.md", md);
}

}  // namespace lfd

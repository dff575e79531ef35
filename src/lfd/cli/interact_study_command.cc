// lfd interact touch-study: the direct-touch study (thesis 5.4.2) from simulated participants,
// recorded sessions, or one live session (docs/interaction.md "The direct-touch study").
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <regex>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "lfd/cli/commands.h"
#include "lfd/display/display_json.h"
#include "lfd/interact/leap_recording.h"
#include "lfd/interact/leap_service.h"
#include "lfd/interact/touch_study_report.h"
#include "lfd/util/error.h"
#include "lfd/util/output_files.h"
#include "lfd/util/json.h"

namespace lfd::cli {
namespace {

struct StudyArgs {
  std::string out, display = "desk", sessions, live, calibration;
  int participants = 12, trials = 11, participant = 1;
  uint64_t seed = 1;
  double seconds = 600;
  bool json = false;
};

std::string SessionName(int participant) { return fmt::format("participant_{:02d}", participant); }

void RunStudy(const StudyArgs& a) {
  const Display display = LoadDisplay(a.display);
  TouchStudyOptions o;
  o.trials_per_condition = a.trials;
  const Affine34 display_from_leap =
      a.calibration.empty() ? DefaultDisplayFromLeap(display) : LeapCalibration::FromJson(JsonValue::Load(a.calibration)).display_from_leap;
  StagingFolder folder(a.out, output_kind::kTouchStudy);
  std::filesystem::create_directories(folder.path() / "sessions");
  std::vector<TrialResult> trials;
  std::vector<ParticipantAnswers> answers;
  std::string how;
  const auto measure = [&](int participant, const std::vector<LeapFrame>& frames, const std::string& source) {
    TouchSession session(display, PlanTouchSession(participant, display, o, a.seed), display_from_leap, o);
    for (const LeapFrame& f : frames) session.Update(f);
    LFD_REQUIRE(session.done(), "{}: the session ends after {} of {} trials", source, session.results().size(), 2 * o.trials_per_condition);
    trials.insert(trials.end(), session.results().begin(), session.results().end());
  };

  if (!a.live.empty()) {
    // One participant, live: the session runs on the service's frames as they come.
    LeapServiceOptions co;
    co.url = a.live;
    LeapServiceClient client(co);
    TouchSession session(display, PlanTouchSession(a.participant, display, o, a.seed), display_from_leap, o);
    std::vector<LeapFrame> recorded, batch;
    const PlannedTrial* shown = nullptr;
    const auto start = std::chrono::steady_clock::now();
    while (!session.done() && std::chrono::steady_clock::now() - start < std::chrono::duration<double>(a.seconds)) {
      batch.clear();
      client.TakeFrames(&batch);
      for (LeapFrame& f : batch) {
        session.Update(f);
        recorded.push_back(std::move(f));
        if (session.current() != shown && session.current()) {
          const PlannedTrial& t = *session.current();
          const Eigen::Vector3d& c = t.tiles.tiles[static_cast<size_t>(t.tiles.target)];
          // What a renderer shows now, one JSON line per trial.
          std::printf("%s\n", nlohmann::json{{"trial", t.index}, {"condition", TouchConditionName(t.condition)}, {"target", t.tiles.target},
                                             {"target_mm", {c.x(), c.y(), c.z()}}}.dump().c_str());
          std::fflush(stdout);
        }
        shown = session.current();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    WriteLeapRecording(folder.path() / "sessions" / (SessionName(a.participant) + ".jsonl"), recorded);
    trials = session.results();
    how = fmt::format("Participant {} live from {} ({} frames).", a.participant, a.live, recorded.size());
  } else if (!a.sessions.empty()) {
    // Recorded sessions participant_NN.jsonl, with answers participant_NN.json beside them.
    const std::regex name(R"(participant_(\d+)\.jsonl)");
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(a.sessions)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
      std::smatch m;
      const std::string base = file.filename().string();
      if (!std::regex_match(base, m, name)) continue;
      const int participant = std::stoi(m[1]);
      measure(participant, ReadLeapRecording(file).frames, file.string());
      const auto answer_file = file.parent_path() / (SessionName(participant) + ".json");
      if (std::filesystem::exists(answer_file)) answers.push_back(ReadParticipantAnswers(JsonValue::Load(answer_file)));
    }
    LFD_REQUIRE(!trials.empty(), "{}: no session recordings (participant_NN.jsonl)", a.sessions);
    how = fmt::format("From the recorded sessions in {}.", a.sessions);
  } else {
    // Simulated participants; their sessions and answers are written out and read back, as a
    // real study's would be.
    for (int p = 1; p <= a.participants; ++p) {
      const std::vector<PlannedTrial> plan = PlanTouchSession(p, display, o, a.seed);
      const std::vector<LeapFrame> frames =
          SimulateTouchSession(plan, display, display_from_leap, o, SimulatedParticipantOptions{}, a.seed * 1000 + static_cast<uint64_t>(p));
      const auto session_file = folder.path() / "sessions" / (SessionName(p) + ".jsonl");
      const auto answer_file = folder.path() / "sessions" / (SessionName(p) + ".json");
      WriteLeapRecording(session_file, frames);
      WriteJsonFile(answer_file, SimulateAnswers(p, a.seed));
      measure(p, ReadLeapRecording(session_file).frames, session_file.string());
      answers.push_back(ReadParticipantAnswers(JsonValue::Load(answer_file)));
    }
    how = fmt::format("{} simulated participants (seed {}): Fitts'-law reaches to where each judges the target, depth judged worse in "
                      "3D, the device's tremor; sessions and answers in sessions/.",
                      a.participants, a.seed);
  }
  LFD_REQUIRE(!trials.empty(), "touch study: no trials were run");
  nlohmann::json summary_json;
  if (!a.live.empty()) {
    WriteTouchTrials(folder.path() / "trials.csv", trials);  // the statistics wait for every participant (--sessions)
  } else {
    const TouchStudySummary summary = SummarizeTouchStudy(trials, answers);
    WriteTouchStudy(folder.path(), trials, summary, how);
    summary_json = summary.ToJson();
  }
  folder.Commit();
  if (a.json && !summary_json.is_null()) {
    std::printf("%s\n", summary_json.dump(2).c_str());
    return;
  }
  if (summary_json.is_null()) {
    std::printf("%s: %zu trials of participant %d; %s\n", a.out.c_str(), trials.size(), a.participant, how.c_str());
    return;
  }
  const auto& c = summary_json["completion_s"];
  const auto& t = summary_json["time_t_test"];
  std::printf("%s: %d participants; completion 2D %.2f s, 3D %.2f s (means); t(%.0f) = %.3f, p = %.4f\n", a.out.c_str(),
              summary_json["participants"].get<int>(), c["2D"]["mean"].get<double>(), c["3D"]["mean"].get<double>(),
              t["df"].get<double>(), t["t"].get<double>(), t["p"].get<double>());
  if (summary_json.contains("tlx_t_test")) {
    const auto& x = summary_json["tlx_t_test"];
    std::printf("workload (NASA-TLX) t(%.0f) = %.3f, p = %.4f; UEQ novelty t = %.3f, p = %.4f\n", x["df"].get<double>(), x["t"].get<double>(),
                x["p"].get<double>(), summary_json["ueq_t_tests"]["novelty"]["t"].get<double>(),
                summary_json["ueq_t_tests"]["novelty"]["p"].get<double>());
  }
}

}  // namespace

void AddInteractStudyCommand(CLI::App& interact) {
  auto a = std::make_shared<StudyArgs>();
  CLI::App* study = interact.add_subcommand(
      "touch-study", "The direct-touch study (2D against 3D tiles): simulated participants, recorded sessions, or one live session");
  study->add_option("--out", a->out, "Output folder (trials.csv, participants.csv, summary.json, report.md, completion_times.png, sessions/)")
      ->required();
  study->add_option("--display", a->display, "Display preset or JSON file")->capture_default_str();
  study->add_option("--participants", a->participants, "Simulated participants")->check(CLI::Range(2, 1000))->capture_default_str();
  study->add_option("--trials", a->trials, "Trials per condition")->check(CLI::Range(1, 1000))->capture_default_str();
  study->add_option("--seed", a->seed, "Seed of the trial plans (and of the simulated participants)")->capture_default_str();
  study->add_option("--sessions", a->sessions, "Score recorded sessions participant_NN.jsonl (answers participant_NN.json beside them)");
  study->add_option("--live", a->live, "Run one participant's session from the Leap service at this URL (ws://127.0.0.1:6437/v6.json)");
  study->add_option("--participant", a->participant, "With --live: the participant's number (chooses the plan)")->check(CLI::Range(1, 1000));
  study->add_option("--seconds", a->seconds, "With --live: give up after this long")->check(CLI::Range(1.0, 1e6))->capture_default_str();
  study->add_option("--calibration", a->calibration, "A Leap calibration (lfd-leap-calibration JSON)");
  study->add_flag("--json", a->json, "Print the summary as JSON");
  study->callback([a] { RunStudy(*a); });
}

}  // namespace lfd::cli

// `lfd interact …` over the real binary (docs/interaction.md).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "lfd/interact/gesture_cases.h"
#include "lfd/interact/leap_recording.h"
#include "lfd/interact/leap_replay_server.h"
#include "lfd/display/display_json.h"
#include "lfd/interact/touch_study.h"
#include "tests/cli_fixture.h"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using lfd::testing::Cli;
using lfd::testing::Result;

std::filesystem::path LeapData() {
  const char* env = std::getenv("LFD_SHARED_DATA");
  return std::filesystem::path(env ? env : LFD_SHARED_DATA) / "leap";
}

// Every recording of ../shared/data/leap: its frames, duration and hand counts.
TEST_F(Cli, InteractInfoDescribesEveryRecording) {
  const auto root = LeapData();
  LFD_REQUIRE_TEST_DATA(root);
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(root / "recordings")) {
    const Result r = Run("interact info " + e.path().string() + " --json");
    ASSERT_EQ(r.code, 0) << e.path() << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_GT(j["frames"].get<int>(), 50) << e.path();
    EXPECT_GT(j["duration_s"].get<double>(), 0.5) << e.path();
    EXPECT_GE(j["max_hands"].get<int>(), 1) << e.path();
    ++files;
  }
  EXPECT_EQ(files, 13);
  const Result text = Run("interact info " + (root / "recordings" / "three-claps.json").string());
  EXPECT_THAT(text.out, HasSubstr("403 frames"));
  EXPECT_THAT(text.out, HasSubstr("at most 2 hands"));
  const Result bad = Run("interact info " + WriteFile("broken.json", R"({"frames": [{"id": 1}]})"));
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("broken.json frame 0: timestamp: missing"));
}

// A recording starting before 0 or going back in time was described with nonsense rates
// ("12630.02 s, 0.0 frames/s", "50000 frames/s") and exit 0; now exit 1 naming the frame.
TEST_F(Cli, InteractInfoRefusesRecordingsWhoseTimeGoesBack) {
  const Result negative = Run("interact info " + WriteFile("negative.json", R"({"frames": [{"id": 1, "timestamp": -12630006689}, {"id": 2, "timestamp": 20000}]})"));
  EXPECT_EQ(negative.code, 1);
  EXPECT_THAT(negative.err, HasSubstr("negative.json frame 0: timestamp: expected the device's clock in µs"));
  EXPECT_THAT(negative.out, Not(HasSubstr("frames/s")));
  const Result back = Run("interact info " + WriteFile("back.json", R"({"frames": [{"id": 1, "timestamp": 0}, {"id": 2, "timestamp": 40}, {"id": 3, "timestamp": 20}]})"));
  EXPECT_EQ(back.code, 1);
  EXPECT_THAT(back.err, HasSubstr("back.json frame 2: timestamp 20 µs is not after the previous frame's 40 µs"));
  const Result ok = Run("interact info " + WriteFile("ok.json", R"({"frames": [{"id": 1, "timestamp": 0}, {"id": 2, "timestamp": 20000}, {"id": 3, "timestamp": 40000}]})") + " --json");
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(ok.out)["frame_rate"].get<double>(), 50.0);
}

// The calibration study: under 1 mm RMS at 20 samples a marker, falling with more samples.
TEST_F(Cli, CalibrationStudyFallsWithSamplesPerMarker) {
  const Result r = Run("interact calibration-study --display desk --trials 5 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = nlohmann::json::parse(r.out)["rows"];
  ASSERT_EQ(rows.size(), 7u);
  for (const auto& row : rows) {
    if (row["samples"].get<int>() >= 20) {
      EXPECT_LT(row["worst_rms_mm"].get<double>(), 1.0) << row.dump();
    }
  }
  EXPECT_GT(rows[0]["mean_rms_mm"].get<double>(), rows[6]["mean_rms_mm"].get<double>());
}

// The gestures' figure (docs/interaction.md "Gestures") and a recording through the recogniser.
TEST_F(Cli, GestureStudyAndRecordingGestures) {
  const Result study = Run("interact gesture-study --seeds 3 --json");
  ASSERT_EQ(study.code, 0) << study.err;
  const auto rows = nlohmann::json::parse(study.out)["rows"];
  ASSERT_EQ(rows.size(), 7u);
  for (const auto& row : rows) {
    EXPECT_GE(row["worst_reported_fraction"].get<double>(), 0.95) << row.dump();
    EXPECT_EQ(row["spurious_switches"].get<int>(), 0) << row.dump();
  }
  const auto file = LeapData() / "recordings" / "rollAndPitchCropped.json";
  LFD_REQUIRE_TEST_DATA(file);
  const Result r = Run("interact gestures " + file.string() + " --json --states " + (dir_ / "states.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["modes"]["rotate"].get<int>(), 600) << j.dump();
  for (const char* axis : {"x", "y", "z"}) EXPECT_GT(j["turned_deg"][axis].get<double>(), 60.0) << j.dump();
  int lines = 0;
  std::ifstream states(dir_ / "states.jsonl");
  for (std::string line; std::getline(states, line); ++lines) EXPECT_TRUE(nlohmann::json::parse(line).contains("mode"));
  EXPECT_EQ(lines, j["frames"].get<int>());
  const Result map = Run("interact gestures " + file.string() + " --map");
  ASSERT_EQ(map.code, 0) << map.err;
  EXPECT_THAT(map.out, HasSubstr("pan"));
  const Result bad = Run("interact gestures " + file.string() + " --calibration " + WriteFile("c.json", "{}"));
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("c.json"));
}

// A fingertip held on the middle (red) tile for 1.5 s: one touch, drawn and in the states; and
// a model turned by the rotate gesture, as an mp4.
TEST_F(Cli, PlayRendersTheHandsOnTheInteractiveScenes) {
  lfd::HandScript dwell;
  lfd::HandKey k;
  // The index tip is 80 mm along the hand's direction (−z); with the default placement (Leap
  // y 200 at the screen's centre height, its origin 35 mm in front) this puts it on the
  // middle tile's face at z = 37.5 mm.
  k.palm = {0, 200, 82.5};
  dwell.keys = {k, k};
  dwell.keys[1].t = 1.5;
  lfd::SyntheticHandOptions o;
  o.tremor_mm = 1.0;
  const std::string rec = (dir_ / "dwell.jsonl").string();
  lfd::WriteLeapRecording(rec, lfd::SynthesizeHands({dwell}, o));
  const std::string out = (dir_ / "frames").string(), states = (dir_ / "states.jsonl").string();
  const Result r = Run("interact play " + rec + " --fps 10 --width 200 --out " + out + " --states " + states);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("16 frames"));
  EXPECT_THAT(r.out, HasSubstr("1 touches"));
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(out) / "frame_0015.png"));
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(out) / ".lfd-output"));
  int touched = 0, lines = 0;
  std::ifstream in(states);
  for (std::string line; std::getline(in, line); ++lines) {
    const auto j = nlohmann::json::parse(line);
    if (j["touched"] == 1) ++touched;
    EXPECT_NEAR(j["fingertip"][2].get<double>(), 37.5, 5.0) << line;
  }
  EXPECT_EQ(lines, 16);
  EXPECT_EQ(touched, 1);
  // The frame after the touch shows the fingertip filled green where the eye sees it (centre).
  const cv::Mat frame = cv::imread((std::filesystem::path(out) / "frame_0006.png").string());
  ASSERT_FALSE(frame.empty());
  const cv::Vec3b centre = frame.at<cv::Vec3b>(frame.rows / 2, frame.cols / 2);
  EXPECT_GT(centre[1], 150) << centre;
  EXPECT_LT(centre[2], 150) << centre;

  const lfd::GestureCase rotate = lfd::ObjectGestureCases()[0];
  const std::string rot = (dir_ / "rotate.jsonl").string();
  lfd::WriteLeapRecording(rot, lfd::SynthesizeHands(rotate.hands));
  const std::string video = (dir_ / "rotate.mp4").string(), rot_states = (dir_ / "rotate_states.jsonl").string();
  const Result m = Run("interact play " + rot + " --scene layers --fps 2 --width 160 --out " + video + " --states " + rot_states);
  ASSERT_EQ(m.code, 0) << m.err;
  cv::VideoCapture cap(video);
  ASSERT_TRUE(cap.isOpened());
  EXPECT_EQ(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_COUNT)), 10);
  std::ifstream rs(rot_states);
  std::string line;
  for (int i = 0; i < 3; ++i) std::getline(rs, line);  // t = 1 s, during the first turn
  EXPECT_EQ(nlohmann::json::parse(line)["mode"], "rotate");
  EXPECT_LT(nlohmann::json::parse(line)["orientation"][0].get<double>(), 0.99);  // turned

  // A folder lfd did not write is not replaced.
  std::filesystem::create_directories(dir_ / "mine");
  std::ofstream(dir_ / "mine" / "keep.txt") << "mine";
  const Result refused = Run("interact play " + rec + " --out " + (dir_ / "mine").string());
  EXPECT_EQ(refused.code, 1);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "mine" / "keep.txt"));
}

// The direct-touch study from simulated participants, then re-scored from the sessions and
// answer files it wrote — as a real study's recordings would be.
TEST_F(Cli, TouchStudySimulatesWritesAndRescoresSessions) {
  const std::string out = (dir_ / "study").string();
  const Result r = Run("interact touch-study --out " + out + " --participants 4 --trials 3 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["participants"], 4);
  EXPECT_EQ(summary["completed"]["2D"], 12);
  EXPECT_EQ(summary["time_t_test"]["df"], 6);
  for (const char* f : {"trials.csv", "participants.csv", "summary.json", "report.md", "completion_times.png",
                        "sessions/participant_01.jsonl", "sessions/participant_04.json", ".lfd-output"}) {
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(out) / f)) << f;
  }
  const cv::Mat plot = cv::imread((std::filesystem::path(out) / "completion_times.png").string());
  EXPECT_EQ(plot.cols, 640);
  std::ifstream trials(std::filesystem::path(out) / "trials.csv");
  int rows = 0;
  for (std::string line; std::getline(trials, line);) ++rows;
  EXPECT_EQ(rows, 1 + 4 * 6);
  const Result again = Run("interact touch-study --out " + (dir_ / "rescored").string() + " --trials 3 --sessions " + out + "/sessions --json");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(again.out)["time_t_test"], summary["time_t_test"]);
  EXPECT_EQ(nlohmann::json::parse(again.out)["tlx_t_test"], summary["tlx_t_test"]);
  // A broken answer file is named; nothing is written.
  std::filesystem::copy(out + "/sessions", dir_ / "broken", std::filesystem::copy_options::recursive);
  std::ofstream(dir_ / "broken" / "participant_02.json") << R"({"format": "lfd-touch-answers", "version": 1, "participant": 2,
    "conditions": {"2D": {"tlx": {}, "ueq": []}, "3D": {"tlx": {}, "ueq": []}}})";
  const Result bad = Run("interact touch-study --out " + (dir_ / "bad").string() + " --trials 3 --sessions " + (dir_ / "broken").string());
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("participant_02.json"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "bad"));
}

// The calibration from a recorded (here simulated) session of dwells, used by the gestures.
TEST_F(Cli, CalibrateFromASessionAndUseIt) {
  const std::string rec = (dir_ / "calibration.jsonl").string(), out = (dir_ / "calibration.json").string();
  const Result r = Run("interact calibrate " + rec + " --simulate --seed 4 --out " + out + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_LT(j["error_over_volume"]["rms_mm"].get<double>(), 1.0);
  EXPECT_EQ(j["format"], "lfd-leap-calibration");
  const Result again = Run("interact calibrate " + rec);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_THAT(again.out, HasSubstr("10 of 10 markers inliers"));
  const auto file = LeapData() / "recordings" / "pinch.json";
  if (std::filesystem::exists(file)) {
    const Result g = Run("interact gestures " + file.string() + " --calibration " + out);
    EXPECT_EQ(g.code, 0) << g.err;
  }
  // A recording without ten dwells is refused by name.
  const Result bad = Run("interact calibrate " + (LeapData() / "recordings" / "wave.json").string());
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("dwells"));
}

// One live session: a simulated participant's frames served as the Leap service would, the
// study's session run on them as they arrive, and the frames recorded for scoring later.
TEST_F(Cli, TouchStudyRunsALiveSessionFromTheService) {
  const lfd::Display desk = lfd::LoadDisplayPreset("desk");
  lfd::TouchStudyOptions o;
  o.trials_per_condition = 1;
  const std::vector<lfd::PlannedTrial> plan = lfd::PlanTouchSession(1, desk, o, 1);
  std::vector<lfd::LeapFrame> frames =
      lfd::SimulateTouchSession(plan, desk, lfd::DefaultDisplayFromLeap(desk), o, lfd::SimulatedParticipantOptions{}, 7);
  // Half a second of the hand at rest first. The stream starts when the study connects
  // (wait_for_client): a stream already running when it came up late, on a loaded machine, cost
  // it the first trial.
  const int64_t lead = 500000;
  for (lfd::LeapFrame& f : frames) {
    f.timestamp_us += lead;
    f.id += 1000;
  }
  std::vector<lfd::LeapFrame> rest;
  for (int i = 0; i < 55; ++i) {
    lfd::LeapFrame r = frames.front();
    r.id = i + 1;
    r.timestamp_us = i * 9091;
    rest.push_back(r);
  }
  frames.insert(frames.begin(), rest.begin(), rest.end());
  lfd::LeapReplayOptions so;
  so.port = 0;
  so.loop = false;
  so.wait_for_client = true;
  lfd::LeapReplayServer server(frames, so);
  const std::string out = (dir_ / "live").string();
  const Result r = Run("interact touch-study --live ws://127.0.0.1:" + std::to_string(server.port()) +
                       "/v6.json --participant 1 --trials 1 --seconds 30 --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("\"condition\""));  // each trial's target, for a renderer
  EXPECT_THAT(r.out, HasSubstr("2 trials of participant 1"));
  std::ifstream trials(std::filesystem::path(out) / "trials.csv");
  std::string header, first, second;
  std::getline(trials, header);
  std::getline(trials, first);
  std::getline(trials, second);
  EXPECT_THAT(first, ::testing::Not(::testing::EndsWith(",,0")));  // completed
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(out) / "sessions" / "participant_01.jsonl"));
}

}  // namespace

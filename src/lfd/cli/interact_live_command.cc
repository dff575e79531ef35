// lfd interact serve / live: the Leap service's WebSocket stream, served from a recording and
// received live (docs/interaction.md "Live frames").
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

#include "lfd/cli/commands.h"
#include "lfd/interact/leap_calibration.h"
#include "lfd/interact/leap_recording.h"
#include "lfd/interact/leap_replay_server.h"
#include "lfd/interact/leap_service.h"
#include "lfd/interact/map_navigation.h"
#include "lfd/interact/object_gestures.h"
#include "lfd/util/output_files.h"
#include "lfd/util/json.h"

namespace lfd::cli {

void AddInteractLiveCommands(CLI::App& interact) {
  struct ServeArgs {
    std::string file, address = "127.0.0.1";
    int port = 6437, garbage_every = 0;
    double rate = 0, seconds = 0;
    bool once = false;
  };
  auto s = std::make_shared<ServeArgs>();
  CLI::App* serve = interact.add_subcommand("serve", "Serve a recording as the Leap service does (WebSocket, protocol 6), for trying without a device");
  serve->add_option("FILE", s->file, "A Leap recording")->required();
  serve->add_option("--port", s->port, "TCP port (the service's is 6437; 0: any free one, printed)")->check(CLI::Range(0, 65535))->capture_default_str();
  serve->add_option("--address", s->address, "Address to listen on")->capture_default_str();
  serve->add_option("--rate", s->rate, "Frames per second (0: the recording's own timing)")->check(CLI::Range(0.0, 100000.0))->capture_default_str();
  serve->add_flag("--once", s->once, "Play the recording once instead of looping");
  serve->add_option("--garbage-every", s->garbage_every, "Mix in one malformed message every N frames (for testing clients)")->check(CLI::NonNegativeNumber);
  serve->add_option("--seconds", s->seconds, "Stop after this long (0: until killed)")->check(CLI::Range(0.0, 1e7));
  serve->callback([s] {
    LeapReplayOptions o;
    o.port = s->port;
    o.address = s->address;
    o.rate_hz = s->rate;
    o.loop = !s->once;
    o.garbage_every = s->garbage_every;
    LeapRecording r = ReadLeapRecording(s->file);
    const size_t n = r.frames.size();
    LeapReplayServer server(std::move(r.frames), o);
    std::printf("serving %zu frames of %s on ws://%s:%d/v6.json\n", n, s->file.c_str(), s->address.c_str(), server.port());
    std::fflush(stdout);
    const auto start = std::chrono::steady_clock::now();
    while (s->seconds <= 0 || std::chrono::steady_clock::now() - start < std::chrono::duration<double>(s->seconds)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    std::printf("sent %lld frames and %lld malformed messages\n", static_cast<long long>(server.frames_sent()),
                static_cast<long long>(server.garbage_sent()));
  });

  struct LiveArgs {
    std::string url = LeapServiceOptions{}.url, record, states, calibration;
    double seconds = 10;
    int64_t frames = 0;
    bool map = false, json = false;
  };
  auto l = std::make_shared<LiveArgs>();
  CLI::App* live = interact.add_subcommand("live", "Receive the Leap service's frames, run the gestures on them, and record them");
  live->add_option("--url", l->url, "The service's WebSocket")->capture_default_str();
  live->add_option("--seconds", l->seconds, "How long to listen")->check(CLI::Range(0.0, 1e7))->capture_default_str();
  live->add_option("--frames", l->frames, "Stop after this many frames (0: --seconds decides)")->check(CLI::NonNegativeNumber);
  live->add_option("--record", l->record, "Write the frames received as an lfd recording (.jsonl)");
  live->add_option("--states", l->states, "Write the gesture state after every frame as JSON lines");
  live->add_option("--calibration", l->calibration, "A Leap calibration (lfd-leap-calibration JSON)");
  live->add_flag("--map", l->map, "Map navigation instead of the object gestures");
  live->add_flag("--json", l->json, "Print JSON (frames, malformed, dropped, connects, disconnects, modes)");
  live->callback([l] {
    HandTrackOptions tracking;
    if (!l->calibration.empty()) tracking.display_from_leap = LeapCalibration::FromJson(JsonValue::Load(l->calibration)).display_from_leap;
    ObjectGestureOptions oo;
    oo.tracking = tracking;
    MapNavigationOptions mo;
    mo.tracking = tracking;
    ObjectGestures object(ExtentsBox::Unbounded(), oo);
    MapNavigator map(mo);
    LeapServiceOptions co;
    co.url = l->url;
    LeapServiceClient client(co);
    std::vector<LeapFrame> recorded, batch;
    std::string states;
    nlohmann::json modes = nlohmann::json::object();
    int64_t taken = 0;
    const auto start = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - start < std::chrono::duration<double>(l->seconds) && (l->frames == 0 || taken < l->frames)) {
      batch.clear();
      client.TakeFrames(&batch);
      for (LeapFrame& f : batch) {
        if (l->frames > 0 && taken >= l->frames) break;
        ++taken;
        const std::string mode = l->map ? MapGestureName(map.Update(f).mode) : ObjectGestureName(object.Update(f).mode);
        modes[mode] = modes.value(mode, 0) + 1;
        if (!l->states.empty()) states += (l->map ? map.state().ToJson() : object.state().ToJson()).dump() + "\n";
        if (!l->record.empty()) recorded.push_back(std::move(f));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));  // a renderer's loop would draw here
    }
    const LeapServiceStats st = client.stats();
    if (!l->record.empty()) WriteLeapRecording(l->record, recorded);
    if (!l->states.empty()) WriteFileAtomic(l->states, states);
    const nlohmann::json out = {{"url", l->url},           {"frames", taken},          {"malformed", st.malformed},
                                {"dropped", st.dropped},   {"connects", st.connects},  {"disconnects", st.disconnects},
                                {"failed_connects", st.failed_connects}, {"modes", modes}, {"last_error", st.last_error}};
    if (l->json) {
      std::printf("%s\n", out.dump(2).c_str());
    } else {
      std::printf("%s: %lld frames, %lld malformed, %lld dropped; %lld connects, %lld disconnects, %lld failed connects\n",
                  l->url.c_str(), static_cast<long long>(taken), static_cast<long long>(st.malformed),
                  static_cast<long long>(st.dropped), static_cast<long long>(st.connects), static_cast<long long>(st.disconnects),
                  static_cast<long long>(st.failed_connects));
    }
  });
}

}  // namespace lfd::cli

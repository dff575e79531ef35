// Hand interaction (docs/interaction.md "Speed"): gesture processing per frame, a service
// message parsed, and a 300 frames/s stream through the WebSocket client into the gestures.
#include <benchmark/benchmark.h>

#include <chrono>
#include <thread>

#include "lfd/interact/gesture_cases.h"
#include "lfd/interact/leap_replay_server.h"
#include "lfd/interact/leap_service.h"

namespace lfd {
namespace {

// Ten seconds of noisy two-hand frames (the translate case looped by its keys).
std::vector<LeapFrame> NoisyFrames(bool map, int which) {
  const GestureCase c = (map ? MapGestureCases() : ObjectGestureCases())[static_cast<size_t>(which)];
  return SynthesizeHands(c.hands, NoisyHands(1));
}

template <typename Recogniser, typename Make>
void RunRecogniser(benchmark::State& state, const std::vector<LeapFrame>& frames, Make make) {
  auto r = make();
  size_t i = 0;
  for (auto _ : state) {
    if (i == frames.size()) {
      state.PauseTiming();
      r = make();
      i = 0;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(r->Update(frames[i++]));
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_ObjectGestures(benchmark::State& state) {
  const std::vector<LeapFrame> frames = NoisyFrames(false, static_cast<int>(state.range(0)));
  state.SetLabel(ObjectGestureCases()[static_cast<size_t>(state.range(0))].name);
  RunRecogniser<ObjectGestures>(state, frames, [] {
    return std::make_unique<ObjectGestures>(ExtentsBox::Unbounded());
  });
}
BENCHMARK(BM_ObjectGestures)->DenseRange(0, 3);

void BM_MapNavigation(benchmark::State& state) {
  const std::vector<LeapFrame> frames = NoisyFrames(true, static_cast<int>(state.range(0)));
  state.SetLabel(MapGestureCases()[static_cast<size_t>(state.range(0))].name);
  RunRecogniser<MapNavigator>(state, frames, [] { return std::make_unique<MapNavigator>(); });
}
BENCHMARK(BM_MapNavigation)->DenseRange(0, 2);

// One message of the service (a two-hand frame with ten pointables) parsed into a frame.
void BM_ParseLeapMessage(benchmark::State& state) {
  LeapFrame f = NoisyFrames(false, 1)[100];
  for (int k = 0; k < 4; ++k) f.pointables.push_back(f.pointables[k % 2]);
  const std::string text = f.ToJson().dump();
  for (auto _ : state) benchmark::DoNotOptimize(ParseLeapMessage(text));
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(text.size()));
  state.SetLabel(std::to_string(text.size()) + " bytes");
}
BENCHMARK(BM_ParseLeapMessage);

// A 300 frames/s service for 3 s: the client receives, a loop takes what is queued every
// 1 ms (a renderer's frame would take longer; the queue absorbs it) and runs the gestures.
// Counters: frames/s received, most frames waiting at one take, frames dropped.
void BM_LiveStream300fps(benchmark::State& state) {
  for (auto _ : state) {
    LeapReplayOptions so;
    so.port = 0;
    so.rate_hz = 300;
    LeapReplayServer server(NoisyFrames(false, 1), so);
    LeapServiceOptions co;
    co.url = "ws://127.0.0.1:" + std::to_string(server.port()) + "/v6.json";
    LeapServiceClient client(co);
    client.WaitForFrames(1, 5.0);
    ObjectGestures gestures(ExtentsBox::Unbounded());
    std::vector<LeapFrame> batch;
    size_t most = 0;
    int64_t processed = 0;
    const auto start = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - start < std::chrono::seconds(3)) {
      batch.clear();
      most = std::max(most, client.TakeFrames(&batch));
      for (const LeapFrame& f : batch) gestures.Update(f);
      processed += static_cast<int64_t>(batch.size());
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.counters["frames_per_s"] = processed / seconds;
    state.counters["most_waiting"] = static_cast<double>(most);
    state.counters["dropped"] = static_cast<double>(client.stats().dropped);
    state.counters["malformed"] = static_cast<double>(client.stats().malformed);
  }
}
BENCHMARK(BM_LiveStream300fps)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

}  // namespace
}  // namespace lfd

BENCHMARK_MAIN();

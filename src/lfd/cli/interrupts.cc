#include "lfd/cli/interrupts.h"

#include <pthread.h>
#include <signal.h>

#include <mutex>
#include <thread>
#include <utility>

#include "lfd/util/output_files.h"

namespace lfd::cli {
namespace {

sigset_t InterruptSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

std::mutex& StopMutex() {
  static std::mutex* mutex = new std::mutex;  // never destroyed: the waiting thread outlives main
  return *mutex;
}
std::function<void()>& StopFunction() {
  static auto* stop = new std::function<void()>;
  return *stop;
}

[[noreturn]] void EndBySignal(int signal) {
  RemoveActiveStagingAndHoldWriters();
  struct sigaction dfl = {};
  dfl.sa_handler = SIG_DFL;
  sigaction(signal, &dfl, nullptr);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, signal);
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  raise(signal);
  _exit(128 + signal);  // not reached: the default action ends the process
}

void WaitForInterrupts() {
  const sigset_t signals = InterruptSignals();
  for (;;) {
    int signal = 0;
    if (sigwait(&signals, &signal) != 0) continue;
    // Called under the lock, so that ~ScopedStopOnInterrupt waits for it: what it stops is
    // still alive. Taken out first: a second signal ends the process.
    std::lock_guard<std::mutex> lock(StopMutex());
    const std::function<void()> stop = std::exchange(StopFunction(), nullptr);
    if (!stop) EndBySignal(signal);
    stop();
  }
}

}  // namespace

void InstallInterruptHandling() {
  static std::once_flag once;
  std::call_once(once, [] {
    const sigset_t signals = InterruptSignals();
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    std::thread(WaitForInterrupts).detach();
  });
}

ScopedStopOnInterrupt::ScopedStopOnInterrupt(std::function<void()> stop) {
  std::lock_guard<std::mutex> lock(StopMutex());
  StopFunction() = std::move(stop);
}

ScopedStopOnInterrupt::~ScopedStopOnInterrupt() {
  std::lock_guard<std::mutex> lock(StopMutex());
  StopFunction() = nullptr;
}

void UnblockInterruptsInChild() {
  const sigset_t signals = InterruptSignals();
  pthread_sigmask(SIG_UNBLOCK, &signals, nullptr);
}

}  // namespace lfd::cli

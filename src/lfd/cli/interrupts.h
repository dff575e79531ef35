#pragma once
// SIGINT and SIGTERM for the whole `lfd` process (DESIGN.md "Reliability rules": a run that is
// interrupted removes its staging). Run() blocks both signals before any thread starts, so every
// thread inherits the block and one waiting thread alone receives them. By default that thread
// removes this run's staging folders and temporary files (RemoveActiveStaging) and ends the
// process by the same signal, so a shell still sees "killed by SIGTERM". A command that stops
// gracefully instead (lfd serve) installs a stop function for as long as it runs; a second
// signal then ends the process the default way.

#include <functional>

namespace lfd::cli {

// Blocks SIGINT and SIGTERM in the calling thread (and every thread it starts later) and starts
// the waiting thread. Called once, first thing in Run().
void InstallInterruptHandling();

// While alive, the first SIGINT or SIGTERM calls `stop` (from the waiting thread) instead of
// ending the process.
class ScopedStopOnInterrupt {
 public:
  explicit ScopedStopOnInterrupt(std::function<void()> stop);
  ~ScopedStopOnInterrupt();
  ScopedStopOnInterrupt(const ScopedStopOnInterrupt&) = delete;
  ScopedStopOnInterrupt& operator=(const ScopedStopOnInterrupt&) = delete;
};

// For a child process between fork() and exec(): unblocks the signals again, so that the
// program it runs can be stopped by them.
void UnblockInterruptsInChild();

}  // namespace lfd::cli

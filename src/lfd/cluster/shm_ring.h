#pragma once
// A render node's presentation to a display driver through shared memory (docs/cluster.md
// "Presentation"): a POSIX shared-memory ring of the node's newest module images, which a
// driver process maps and reads without copying through sockets or files. The node writes;
// any number of readers take the newest complete frame, never a half-written one (each slot
// has a sequence number, odd while it is written: a seqlock).
//
// Layout of /dev/shm/NAME (little-endian, 64-byte aligned):
//   header  "LFDRING1" u32 version(1) u32 slots u32 modules u32 width u32 height u32 channels(3)
//           u32 first_module u64 slot_bytes u64 frames_written
//   slots   each: u64 sequence u64 frame_id i64 capture_time_ns i64 written_time_ns, padded to
//           64 bytes, then modules × height × width × 3 bytes (BGR, rows top to bottom)

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace lfd {

struct ShmRingGeometry {
  int slots = 3, modules = 1, width = 0, height = 0, first_module = 0;
};

class ShmRingWriter {
 public:
  // Creates /NAME (a name of 1…200 letters, digits, '-', '_' or '.'). An existing segment of
  // that name is taken over only when it is an lfd ring of the same geometry (a node started
  // again); anything else is refused by name, never overwritten.
  ShmRingWriter(const std::string& name, const ShmRingGeometry& geometry);
  ~ShmRingWriter();  // unlinks the name (readers keep their mapping)
  ShmRingWriter(const ShmRingWriter&) = delete;
  ShmRingWriter& operator=(const ShmRingWriter&) = delete;
  // modules: `geometry.modules` CV_8UC3 images of width × height.
  void Write(uint64_t frame_id, int64_t capture_time_ns, const std::vector<cv::Mat>& modules);
  uint64_t written() const;

 private:
  std::string name_;
  ShmRingGeometry g_;
  size_t bytes_ = 0;
  void* base_ = nullptr;
};

struct ShmRingFrame {
  uint64_t frame_id = 0;
  int64_t capture_time_ns = 0, written_time_ns = 0;
  std::vector<cv::Mat> modules;
};

class ShmRingReader {
 public:
  // Maps /NAME; InputError naming it and the field when it is not an lfd ring or its size
  // does not match its header.
  explicit ShmRingReader(const std::string& name);
  ~ShmRingReader();
  ShmRingReader(const ShmRingReader&) = delete;
  ShmRingReader& operator=(const ShmRingReader&) = delete;
  const ShmRingGeometry& geometry() const { return g_; }
  // The newest complete frame (copied out); nullopt before the first.
  std::optional<ShmRingFrame> Latest() const;

 private:
  std::string name_;
  ShmRingGeometry g_;
  size_t bytes_ = 0, slot_bytes_ = 0;
  void* base_ = nullptr;
};

}  // namespace lfd

#include "lfd/cluster/shm_ring.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include "lfd/util/error.h"

namespace lfd {
namespace {

std::string Name(const std::string& what) { return "lfd-test-" + what + "-" + std::to_string(::getpid()); }

std::vector<cv::Mat> Modules(int n, int w, int h, int value) {
  std::vector<cv::Mat> out;
  for (int k = 0; k < n; ++k) out.emplace_back(h, w, CV_8UC3, cv::Scalar::all((value + k) % 256));
  return out;
}

TEST(ShmRing, AReaderGetsTheNewestCompleteFrame) {
  const std::string name = Name("ring");
  ShmRingWriter writer(name, {3, 2, 40, 30, 6});
  ShmRingReader reader(name);
  EXPECT_EQ(reader.geometry().modules, 2);
  EXPECT_EQ(reader.geometry().first_module, 6);
  EXPECT_FALSE(reader.Latest().has_value());
  for (int f = 0; f < 7; ++f) writer.Write(static_cast<uint64_t>(f), 1000 + f, Modules(2, 40, 30, 10 * f));
  const std::optional<ShmRingFrame> latest = reader.Latest();
  ASSERT_TRUE(latest.has_value());
  EXPECT_EQ(latest->frame_id, 6u);
  EXPECT_EQ(latest->capture_time_ns, 1006);
  ASSERT_EQ(latest->modules.size(), 2u);
  EXPECT_EQ(latest->modules[1].at<cv::Vec3b>(29, 39)[0], 61);
  EXPECT_EQ(writer.written(), 7u);
  EXPECT_THROW(writer.Write(7, 0, Modules(1, 40, 30, 0)), InputError);
  EXPECT_THROW(writer.Write(7, 0, Modules(2, 41, 30, 0)), InputError);
}

// Read while the node writes as fast as it can: every frame read is whole (one value).
TEST(ShmRing, NoReaderEverSeesAHalfWrittenFrame) {
  const std::string name = Name("race");
  ShmRingWriter writer(name, {2, 2, 256, 128, 0});
  std::atomic<bool> done{false};
  int reads = 0, torn = 0;
  std::thread reading([&] {
    ShmRingReader reader(name);
    while (!done) {
      const std::optional<ShmRingFrame> f = reader.Latest();
      if (!f) continue;
      ++reads;
      const int v = f->modules[0].at<cv::Vec3b>(0, 0)[0];
      for (int k = 0; k < 2; ++k) {
        cv::Mat diff;
        cv::absdiff(f->modules[static_cast<size_t>(k)], cv::Scalar::all((v + k) % 256), diff);
        if (cv::countNonZero(diff.reshape(1)) != 0) ++torn;
      }
      if (v != static_cast<int>(f->frame_id % 256)) ++torn;
    }
  });
  for (int f = 0; f < 3000; ++f) writer.Write(static_cast<uint64_t>(f), 0, Modules(2, 256, 128, f % 256));
  done = true;
  reading.join();
  EXPECT_GT(reads, 0);
  EXPECT_EQ(torn, 0);
}

TEST(ShmRing, ForeignOrBrokenSegmentsAreRefusedAndNeverOverwritten) {
  const std::string name = Name("foreign");
  // Somebody else's segment of that name.
  const int fd = shm_open(("/" + name).c_str(), O_RDWR | O_CREAT | O_EXCL, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(ftruncate(fd, 4096), 0);
  ASSERT_EQ(pwrite(fd, "somebody else's data", 20, 0), 20);
  close(fd);
  try {
    ShmRingWriter w(name, {3, 1, 8, 8, 0});
    ADD_FAILURE() << "took over a foreign segment";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not touched"), std::string::npos) << e.what();
  }
  try {
    ShmRingReader r(name);
    ADD_FAILURE() << "read a foreign segment";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("magic"), std::string::npos) << e.what();
  }
  char back[21] = {};
  const int again = shm_open(("/" + name).c_str(), O_RDONLY, 0);
  ASSERT_GE(again, 0);
  ASSERT_EQ(pread(again, back, 20, 0), 20);
  close(again);
  EXPECT_STREQ(back, "somebody else's data");
  shm_unlink(("/" + name).c_str());
  // A node started again takes over its own ring.
  const std::string own = Name("own");
  {
    ShmRingWriter first(own, {3, 1, 8, 8, 0});
    first.Write(0, 0, Modules(1, 8, 8, 1));
    ShmRingWriter second(own, {3, 1, 8, 8, 0});  // the same geometry: an lfd ring, reused
    second.Write(1, 0, Modules(1, 8, 8, 2));
  }
  EXPECT_THROW(ShmRingReader("no-such-ring-" + std::to_string(::getpid())), InputError);
  EXPECT_THROW(ShmRingWriter("bad/name", {3, 1, 8, 8, 0}), InputError);
  EXPECT_THROW(ShmRingWriter(Name("tiny"), {1, 1, 8, 8, 0}), InputError);
}

}  // namespace
}  // namespace lfd

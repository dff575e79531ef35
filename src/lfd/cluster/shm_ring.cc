#include "lfd/cluster/shm_ring.h"

#include <atomic>
#include <chrono>
#include <cstring>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lfd/util/error.h"

namespace lfd {
namespace {

constexpr char kMagic[8] = {'L', 'F', 'D', 'R', 'I', 'N', 'G', '1'};
constexpr uint32_t kVersion = 1;
constexpr size_t kHeaderBytes = 64, kSlotHeaderBytes = 64;
constexpr size_t kMaxBytes = size_t{8} << 30;

struct Header {
  char magic[8];
  uint32_t version, slots, modules, width, height, channels, first_module;
  uint64_t slot_bytes;
  std::atomic<uint64_t> frames_written;
};
static_assert(sizeof(Header) <= kHeaderBytes, "ring header must fit its 64 bytes");

struct SlotHeader {
  std::atomic<uint64_t> sequence;  // odd while being written
  uint64_t frame_id;
  int64_t capture_time_ns, written_time_ns;
};
static_assert(sizeof(SlotHeader) <= kSlotHeaderBytes, "slot header must fit its 64 bytes");
static_assert(std::atomic<uint64_t>::is_always_lock_free, "the ring needs lock-free 64-bit atomics across processes");

void CheckName(const std::string& name) {
  LFD_REQUIRE(!name.empty() && name.size() <= 200, "shared-memory ring \"{}\": a name of 1…200 characters", name);
  for (const char c : name) {
    LFD_REQUIRE(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.',
                "shared-memory ring \"{}\": only letters, digits, '-', '_' and '.'", name);
  }
}

size_t ModuleBytes(const ShmRingGeometry& g) { return static_cast<size_t>(g.width) * static_cast<size_t>(g.height) * 3; }
size_t SlotBytes(const ShmRingGeometry& g) { return kSlotHeaderBytes + ModuleBytes(g) * static_cast<size_t>(g.modules); }

Header* HeaderOf(void* base) { return static_cast<Header*>(base); }
char* SlotOf(void* base, size_t slot_bytes, uint64_t slot) {
  return static_cast<char*>(base) + kHeaderBytes + slot_bytes * slot;
}

int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

ShmRingWriter::ShmRingWriter(const std::string& name, const ShmRingGeometry& g) : name_(name), g_(g) {
  CheckName(name);
  LFD_REQUIRE(g.slots >= 2 && g.slots <= 64 && g.modules >= 1 && g.modules <= 1024 && g.width >= 1 && g.width <= 16384 &&
                  g.height >= 1 && g.height <= 16384 && g.first_module >= 0,
              "shared-memory ring {}: {} slots of {} modules of {}×{}: expected 2…64 slots, 1…1024 modules, sides 1…16384",
              name, g.slots, g.modules, g.width, g.height);
  bytes_ = kHeaderBytes + SlotBytes(g) * static_cast<size_t>(g.slots);
  LFD_REQUIRE(bytes_ <= kMaxBytes, "shared-memory ring {}: {:.1f} GB, more than 8 GB", name, bytes_ / 1e9);
  const std::string path = "/" + name;
  int fd = shm_open(path.c_str(), O_RDWR | O_CREAT | O_EXCL, 0644);
  if (fd < 0 && errno == EEXIST) {
    // Someone's segment: ours only if it is an lfd ring of this geometry.
    fd = shm_open(path.c_str(), O_RDWR, 0);
    LFD_REQUIRE(fd >= 0, "shared-memory ring {}: exists and cannot be opened: {}", name, std::strerror(errno));
    struct stat st {};
    fstat(fd, &st);
    Header h{};
    const bool readable = static_cast<size_t>(st.st_size) == bytes_ && pread(fd, &h, sizeof(h), 0) == sizeof(h);
    const bool same = readable && std::memcmp(h.magic, kMagic, 8) == 0 && h.version == kVersion &&
                      h.slots == static_cast<uint32_t>(g.slots) && h.modules == static_cast<uint32_t>(g.modules) &&
                      h.width == static_cast<uint32_t>(g.width) && h.height == static_cast<uint32_t>(g.height);
    if (!same) {
      close(fd);
      ThrowInputError("shared-memory ring {}: /dev/shm{} exists and is not an lfd ring of this geometry; not touched "
                      "(remove it, or choose another name)", name, path);
    }
  } else {
    LFD_REQUIRE(fd >= 0, "shared-memory ring {}: cannot be created: {}", name, std::strerror(errno));
    if (ftruncate(fd, static_cast<off_t>(bytes_)) != 0) {
      const int e = errno;
      close(fd);
      shm_unlink(path.c_str());
      ThrowInputError("shared-memory ring {}: cannot be sized to {} bytes: {}", name, bytes_, std::strerror(e));
    }
  }
  base_ = mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  close(fd);
  LFD_REQUIRE(base_ != MAP_FAILED, "shared-memory ring {}: cannot be mapped: {}", name, std::strerror(errno));
  Header* h = HeaderOf(base_);
  std::memcpy(h->magic, kMagic, 8);
  h->version = kVersion;
  h->slots = static_cast<uint32_t>(g.slots);
  h->modules = static_cast<uint32_t>(g.modules);
  h->width = static_cast<uint32_t>(g.width);
  h->height = static_cast<uint32_t>(g.height);
  h->channels = 3;
  h->first_module = static_cast<uint32_t>(g.first_module);
  h->slot_bytes = SlotBytes(g);
}

ShmRingWriter::~ShmRingWriter() {
  if (base_ && base_ != MAP_FAILED) munmap(base_, bytes_);
  shm_unlink(("/" + name_).c_str());
}

uint64_t ShmRingWriter::written() const { return HeaderOf(base_)->frames_written.load(std::memory_order_acquire); }

void ShmRingWriter::Write(uint64_t frame_id, int64_t capture_time_ns, const std::vector<cv::Mat>& modules) {
  LFD_REQUIRE(modules.size() == static_cast<size_t>(g_.modules), "shared-memory ring {}: {} module images, the ring holds {}",
              name_, modules.size(), g_.modules);
  Header* h = HeaderOf(base_);
  const uint64_t n = h->frames_written.load(std::memory_order_relaxed);
  char* slot = SlotOf(base_, h->slot_bytes, n % static_cast<uint64_t>(g_.slots));
  auto* sh = reinterpret_cast<SlotHeader*>(slot);
  const uint64_t seq = sh->sequence.load(std::memory_order_relaxed);
  sh->sequence.store(seq | 1, std::memory_order_relaxed);  // odd: being written
  std::atomic_thread_fence(std::memory_order_release);
  sh->frame_id = frame_id;
  sh->capture_time_ns = capture_time_ns;
  char* pixels = slot + kSlotHeaderBytes;
  for (size_t k = 0; k < modules.size(); ++k) {
    const cv::Mat& m = modules[k];
    LFD_REQUIRE(m.type() == CV_8UC3 && m.cols == g_.width && m.rows == g_.height,
                "shared-memory ring {}: module image {} is {}×{}, the ring holds {}×{} colour", name_, k, m.cols, m.rows,
                g_.width, g_.height);
    cv::Mat dst(g_.height, g_.width, CV_8UC3, pixels + k * ModuleBytes(g_));
    m.copyTo(dst);
  }
  sh->written_time_ns = SteadyNs();
  sh->sequence.store((seq | 1) + 1, std::memory_order_release);  // even: complete
  h->frames_written.store(n + 1, std::memory_order_release);
}

ShmRingReader::ShmRingReader(const std::string& name) : name_(name) {
  CheckName(name);
  const std::string path = "/" + name;
  const int fd = shm_open(path.c_str(), O_RDONLY, 0);
  LFD_REQUIRE(fd >= 0, "shared-memory ring {}: cannot be opened: {}", name, std::strerror(errno));
  struct stat st {};
  fstat(fd, &st);
  bytes_ = static_cast<size_t>(st.st_size);
  if (bytes_ < kHeaderBytes) {
    close(fd);
    ThrowInputError("shared-memory ring {}: {} bytes, shorter than its header", name, bytes_);
  }
  base_ = mmap(nullptr, bytes_, PROT_READ, MAP_SHARED, fd, 0);
  close(fd);
  LFD_REQUIRE(base_ != MAP_FAILED, "shared-memory ring {}: cannot be mapped: {}", name, std::strerror(errno));
  const Header* h = HeaderOf(base_);
  auto fail = [&](const std::string& what) {
    munmap(base_, bytes_);
    base_ = nullptr;
    ThrowInputError("shared-memory ring {}: {}", name, what);
  };
  if (std::memcmp(h->magic, kMagic, 8) != 0) fail("not an lfd ring (magic)");
  if (h->version != kVersion) fail("version " + std::to_string(h->version) + ", this reader reads 1");
  if (h->channels != 3) fail("channels " + std::to_string(h->channels) + ", expected 3");
  g_ = {static_cast<int>(h->slots), static_cast<int>(h->modules), static_cast<int>(h->width), static_cast<int>(h->height),
        static_cast<int>(h->first_module)};
  if (h->slots < 2 || h->slots > 64 || h->modules < 1 || h->modules > 1024 || h->width < 1 || h->width > 16384 ||
      h->height < 1 || h->height > 16384) {
    fail("slots, modules or size out of range");
  }
  slot_bytes_ = SlotBytes(g_);
  if (h->slot_bytes != slot_bytes_) fail("slot_bytes " + std::to_string(h->slot_bytes) + ", the geometry needs " + std::to_string(slot_bytes_));
  if (bytes_ != kHeaderBytes + slot_bytes_ * static_cast<size_t>(g_.slots)) {
    fail("size " + std::to_string(bytes_) + " bytes does not match its header");
  }
}

ShmRingReader::~ShmRingReader() {
  if (base_) munmap(base_, bytes_);
}

std::optional<ShmRingFrame> ShmRingReader::Latest() const {
  const Header* h = HeaderOf(base_);
  for (int attempt = 0; attempt < 100; ++attempt) {
    const uint64_t n = h->frames_written.load(std::memory_order_acquire);
    if (n == 0) return std::nullopt;
    const char* slot = SlotOf(base_, slot_bytes_, (n - 1) % static_cast<uint64_t>(g_.slots));
    const auto* sh = reinterpret_cast<const SlotHeader*>(slot);
    const uint64_t before = sh->sequence.load(std::memory_order_acquire);
    if (before & 1) continue;  // being written: the writer lapped us
    ShmRingFrame f;
    f.frame_id = sh->frame_id;
    f.capture_time_ns = sh->capture_time_ns;
    f.written_time_ns = sh->written_time_ns;
    for (int k = 0; k < g_.modules; ++k) {
      f.modules.push_back(cv::Mat(g_.height, g_.width, CV_8UC3,
                                  const_cast<char*>(slot + kSlotHeaderBytes + static_cast<size_t>(k) * ModuleBytes(g_)))
                              .clone());
    }
    std::atomic_thread_fence(std::memory_order_acquire);
    if (sh->sequence.load(std::memory_order_relaxed) == before) return f;
  }
  return std::nullopt;  // the writer kept lapping (a reader far slower than the node)
}

}  // namespace lfd

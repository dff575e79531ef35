#pragma once
// What the front end sends on each stream and how a node reads it back (thesis 3.6 masks at
// the acquisition side, 3.5.3 / 8.1.1 per-node masks; docs/cluster.md "Streams"). A stream
// carries either every camera's whole image ("none") or only the pixels its receivers read:
// the whole display's usage masks on the "display" stream, or node K's on "node/K". Reduced
// streams are packed raw 3D frames (transmit/frame_packing.h); their parts are the packed
// regions, one per used camera, coded per region as JPEG, PNG or raw, or the whole packed frame
// as one H.264 packet (keyframes every GOP; a receiver starts at a keyframe and restarts at
// the next one after a gap).
//
// Every message's layout JSON names its stream session: a front end draws a new one when it
// starts, so a node hears a restarted front end as a new stream (frame ids start again) and
// resets what it keeps (the H.264 decoder).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "lfd/capture/rig.h"
#include "lfd/cluster/frame_codec.h"
#include "lfd/cluster/frame_message.h"
#include "lfd/display/display.h"
#include "lfd/transmit/frame_packing.h"
#include "lfd/transmit/h264_stream.h"

namespace lfd {

enum class StreamReduction {
  kNone,     // one "display" stream of whole camera images
  kDisplay,  // one "display" stream of the pixels any module reads
  kNode,     // one "node/K" stream per node of the pixels node K's modules read
};
StreamReduction ParseStreamReduction(const std::string& name);  // none | display | node
const char* StreamReductionName(StreamReduction reduction);

struct StreamCodingOptions {
  StreamReduction reduction = StreamReduction::kNone;
  FrameCodec codec = FrameCodec::kJpeg;  // per camera (region); kH264: the packed frame (reduced streams only)
  int jpeg_quality = 90;
  H264Options h264;                      // gop = the keyframe period
  void Check() const;
};

// One stream's plan: its name, and for reduced streams the packing of its pixels.
struct StreamPlan {
  std::string stream;
  std::optional<PackLayout> layout;  // nullopt: whole cameras
  std::optional<UsageMasks> masks;   // for packing (mask mode fills unread pixels from read ones)
};

// The streams for nodes [0, nodes) of `display` (nodes ≤ 0: all): one for kNone and kDisplay,
// one per node for kNode. kNone needs no display (it may be null); InputError for the others
// without one, or when the display reads nothing of the rig.
std::vector<StreamPlan> PlanStreams(const Display* display, const Rig& rig, const Sim3d& display_from_world,
                                    StreamReduction reduction, int nodes);
// The stream node `node` subscribes to.
std::string NodeStreamName(StreamReduction reduction, int node);

// A random session id (never 0), drawn once per front-end start.
uint64_t NewStreamSession();

// Codes a stream's frames. Stateful for H.264 (the encoder's reference frames).
class StreamEncoder {
 public:
  StreamEncoder(const Rig& rig, StreamPlan plan, const StreamCodingOptions& options, uint64_t session);
  ~StreamEncoder();
  // cameras: 8-bit BGR, one per rig camera, in rig order.
  FrameMessage Encode(const std::vector<cv::Mat>& cameras, uint64_t frame_id, int64_t capture_time_ns);
  // The next frame is a keyframe (a node joined).
  void ForceKeyframe();
  const std::string& stream() const { return plan_.stream; }

 private:
  const Rig& rig_;
  StreamPlan plan_;
  StreamCodingOptions options_;
  uint64_t session_;
  std::unique_ptr<H264Encoder> h264_;
};

// Reads a stream's messages back into camera images (zero where nothing was sent).
class StreamDecoder {
 public:
  explicit StreamDecoder(const Rig& rig) : rig_(rig) {}
  ~StreamDecoder();
  // The cameras of one message; nullopt when it cannot be decoded yet: an H.264 stream joined
  // (or broken by a gap in the frame ids) before its next keyframe — counted in waiting().
  // InputError naming the frame when the message is not a stream of this rig. The images of a
  // packed stream share the decoder's buffers: valid until the next Decode.
  std::optional<std::vector<cv::Mat>> Decode(const FrameMessage& message);
  // Keeps an H.264 stream's decoder in step with a message that will not be shown (a node
  // that fell behind skips to the newest frame but must decode every one); no-op otherwise.
  void Absorb(const FrameMessage& message);
  uint64_t waiting() const { return waiting_; }    // messages before a keyframe
  uint64_t sessions() const { return sessions_; }  // stream sessions heard (a front-end restart adds one)

 private:
  struct Header;
  Header ReadHeader(const FrameMessage& message);
  std::optional<cv::Mat> DecodeH264(const FrameMessage& message, const Header& header);

  const Rig& rig_;
  uint64_t session_ = 0, last_frame_ = 0, waiting_ = 0, sessions_ = 0;
  nlohmann::json layout_pack_;  // the packing layout_ was read from
  std::vector<cv::Mat> cameras_;  // kept from frame to frame; empty until a packed frame of layout_pack_
  std::optional<PackLayout> layout_;
  std::unique_ptr<H264Decoder> h264_;
  bool h264_in_step_ = false;
};

}  // namespace lfd

#include "lfd/cluster/stream_coding.h"

#include <random>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "lfd/lightfield/conversion_table.h"
#include "lfd/transmit/usage_masks.h"
#include "lfd/util/error.h"
#include "lfd/util/json.h"

namespace lfd {

StreamReduction ParseStreamReduction(const std::string& name) {
  if (name == "none") return StreamReduction::kNone;
  if (name == "display") return StreamReduction::kDisplay;
  if (name == "node") return StreamReduction::kNode;
  ThrowInputError("stream reduction \"{}\": expected none, display or node", name);
}

const char* StreamReductionName(StreamReduction r) {
  switch (r) {
    case StreamReduction::kNone: return "none";
    case StreamReduction::kDisplay: return "display";
    case StreamReduction::kNode: return "node";
  }
  return "?";
}

void StreamCodingOptions::Check() const {
  if (codec == FrameCodec::kH264) {
    LFD_REQUIRE(reduction != StreamReduction::kNone,
                "stream coding: h264 codes packed frames; choose reduction display or node, not none");
    h264.Check();
  } else {
    FrameCodingOptions{codec, jpeg_quality}.Check();
  }
}

std::vector<StreamPlan> PlanStreams(const Display* display_or_null, const Rig& rig, const Sim3d& display_from_world,
                                    StreamReduction reduction, int nodes) {
  if (reduction == StreamReduction::kNone) return {StreamPlan{"display", std::nullopt, std::nullopt}};
  LFD_REQUIRE(display_or_null != nullptr, "streams: reduction {} needs the display whose pixels it keeps",
              StreamReductionName(reduction));
  const Display& display = *display_or_null;
  const int n = nodes <= 0 ? display.num_nodes() : std::min(nodes, display.num_nodes());
  const ConversionGeometry geometry{&display, &rig, display_from_world};
  const EntryComputer computer(geometry);
  std::vector<UsageMasks> masks;
  for (int k = 0; k < n; ++k) {
    const auto [first, last] = display.ModulesOfNode(k);
    masks.push_back(ComputeUsageMasks(computer, display, rig, first, last));
  }
  if (reduction == StreamReduction::kDisplay) {
    for (size_t k = 1; k < masks.size(); ++k) masks[0].Merge(masks[k]);
    masks.resize(1);
  }
  std::vector<StreamPlan> plans;
  for (size_t k = 0; k < masks.size(); ++k) {
    const std::string name = reduction == StreamReduction::kDisplay ? "display" : NodeStreamName(reduction, static_cast<int>(k));
    LFD_REQUIRE(masks[k].ViewsUsed() > 0, "stream {}: display {} reads none of rig {}'s pixels", name, display.name(),
                rig.name);
    PackLayout layout = MakePackLayout(masks[k], PackMode::kMask);
    for (const Camera& c : rig.cameras) layout.camera_names.push_back(c.name);
    plans.push_back({name, std::move(layout), std::move(masks[k])});
  }
  return plans;
}

std::string NodeStreamName(StreamReduction reduction, int node) {
  return reduction == StreamReduction::kNode ? fmt::format("node/{}", node) : "display";
}

uint64_t NewStreamSession() {
  std::random_device rd;
  std::mt19937_64 g((static_cast<uint64_t>(rd()) << 32) ^ rd() ^
                    static_cast<uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()));
  uint64_t s = 0;
  while (s == 0) s = g();
  return s;
}

StreamEncoder::StreamEncoder(const Rig& rig, StreamPlan plan, const StreamCodingOptions& o, uint64_t session)
    : rig_(rig), plan_(std::move(plan)), options_(o), session_(session) {
  o.Check();
  LFD_REQUIRE(o.codec != FrameCodec::kH264 || plan_.layout, "stream {}: h264 needs a reduced (packed) stream",
              plan_.stream);
  if (o.codec == FrameCodec::kH264) h264_ = std::make_unique<H264Encoder>(plan_.layout->width, plan_.layout->height, o.h264);
}

StreamEncoder::~StreamEncoder() = default;

void StreamEncoder::ForceKeyframe() {
  if (h264_) h264_->ForceKeyframe();
}

FrameMessage StreamEncoder::Encode(const std::vector<cv::Mat>& cameras, uint64_t frame_id, int64_t capture_time_ns) {
  const std::string session = fmt::format("{:016x}", session_);
  if (!plan_.layout) {
    FrameMessage m = EncodeMultiviewFrame(rig_, cameras, frame_id, capture_time_ns, {options_.codec, options_.jpeg_quality});
    nlohmann::json layout = nlohmann::json::parse(m.layout_json);
    layout["session"] = session;
    m.layout_json = layout.dump();
    return m;
  }
  LFD_REQUIRE(cameras.size() == rig_.cameras.size(), "frame {}: {} images for rig {}'s {} cameras", frame_id,
              cameras.size(), rig_.name, rig_.cameras.size());
  const PackLayout& layout = *plan_.layout;
  const cv::Mat packed = PackFrame(layout, *plan_.masks, cameras);
  FrameMessage m;
  m.frame_id = frame_id;
  m.capture_time_ns = capture_time_ns;
  m.stream = plan_.stream;
  bool keyframe = true;
  if (h264_) {
    H264Packet p = h264_->Encode(packed);
    keyframe = p.keyframe;
    m.parts.push_back({0, FrameCodec::kH264, std::move(p.bytes)});
  } else {
    for (const PackLayout::Region& r : layout.regions) {
      m.parts.push_back({static_cast<uint16_t>(r.camera), options_.codec,
                         EncodeImageBytes(packed(r.packed_rect()), options_.codec, options_.jpeg_quality,
                                          fmt::format("frame {}: camera {} region", frame_id, rig_.cameras[r.camera].name))});
    }
  }
  m.layout_json = nlohmann::json{{"kind", "packed"},
                                 {"session", session},
                                 {"codec", FrameCodecName(options_.codec)},
                                 {"keyframe", keyframe},
                                 {"pack", layout.ToJson()}}
                      .dump();
  return m;
}

struct StreamDecoder::Header {
  std::string kind;
  bool keyframe = true;
  bool h264 = false;
};

StreamDecoder::~StreamDecoder() = default;

StreamDecoder::Header StreamDecoder::ReadHeader(const FrameMessage& m) {
  const JsonValue j = JsonValue::Parse(m.layout_json, fmt::format("frame {} layout", m.frame_id));
  if (!j.IsObject()) j.Fail("an object");
  Header h;
  h.kind = j.Get("kind").AsString();
  if (h.kind != "cameras" && h.kind != "packed") j.Get("kind").Fail("\"cameras\" or \"packed\"");
  // The whole layout is checked before anything is kept from it (a bad message must not look
  // like a new session).
  if (h.kind == "cameras") {
    CheckMultiviewLayout(rig_, m);
  } else {
    j.ExpectOnlyKeys({"kind", "session", "codec", "keyframe", "pack"});
    h.keyframe = j.Get("keyframe").AsBool();
    const JsonValue codec = j.Get("codec");
    const std::string name = codec.AsString();
    if (name != "raw" && name != "jpeg" && name != "png" && name != "h264") codec.Fail("\"raw\", \"jpeg\", \"png\" or \"h264\"");
    h.h264 = name == FrameCodecName(FrameCodec::kH264);
    for (size_t k = 0; k < m.parts.size(); ++k) {
      LFD_REQUIRE(name == FrameCodecName(m.parts[k].codec), "frame {}: part {} is {}, the layout says codec {}", m.frame_id, k,
                  FrameCodecName(m.parts[k].codec), name);
    }
  }
  std::optional<PackLayout> new_layout;  // a packing other than the one kept
  if (h.kind == "packed" && j.Get("pack").raw() != layout_pack_) {
    PackLayout l = PackLayout::FromJson(j.Get("pack"));
    LFD_REQUIRE(l.cameras.size() == rig_.cameras.size(), "frame {}: the packed layout has {} cameras, rig {} has {}",
                m.frame_id, l.cameras.size(), rig_.name, rig_.cameras.size());
    for (size_t c = 0; c < l.cameras.size(); ++c) {
      LFD_REQUIRE(l.cameras[c].width == rig_.cameras[c].width && l.cameras[c].height == rig_.cameras[c].height,
                  "frame {}: the packed layout's camera {} is {}×{}, rig {} says {}×{}", m.frame_id,
                  rig_.cameras[c].name, l.cameras[c].width, l.cameras[c].height, rig_.name, rig_.cameras[c].width,
                  rig_.cameras[c].height);
    }
    new_layout.emplace(std::move(l));
  }
  // A message without a session (a version-1 sender before sessions) counts as session 0.
  const uint64_t session = j.Has("session") ? ParseStreamSession(j.Get("session")) : 0;
  if (session != session_ || sessions_ == 0) {
    session_ = session;
    ++sessions_;
    h264_in_step_ = false;
  }
  if (new_layout) {
    layout_.emplace(std::move(*new_layout));
    layout_pack_ = j.Get("pack").raw();
    cameras_.clear();  // made again at the new layout's first frame
    h264_in_step_ = false;  // a new packing is a new picture size
  }
  return h;
}

std::optional<cv::Mat> StreamDecoder::DecodeH264(const FrameMessage& m, const Header& h) {
  LFD_REQUIRE(m.parts.size() == 1 && m.parts[0].codec == FrameCodec::kH264,
              "frame {}: an h264 stream's message must hold one h264 part, it holds {}", m.frame_id, m.parts.size());
  const bool in_order = h264_in_step_ && m.frame_id == last_frame_ + 1;
  if (!in_order) {
    h264_in_step_ = false;
    if (!h.keyframe) {
      ++waiting_;
      return std::nullopt;
    }
    h264_ = std::make_unique<H264Decoder>();
  }
  last_frame_ = m.frame_id;
  std::optional<cv::Mat> packed;
  try {
    packed = h264_->Decode(m.parts[0].bytes);
  } catch (const InputError& e) {
    ThrowInputError("frame {}: {}", m.frame_id, e.what());
  }
  LFD_REQUIRE(packed.has_value(), "frame {}: the h264 packet completed no picture; expected one per packet (zero-latency H.264)", m.frame_id);
  LFD_REQUIRE(packed->cols == layout_->width && packed->rows == layout_->height,
              "frame {}: the h264 picture is {}×{}, the layout's packed frame {}×{}", m.frame_id, packed->cols,
              packed->rows, layout_->width, layout_->height);
  h264_in_step_ = true;
  return packed;
}

void StreamDecoder::Absorb(const FrameMessage& m) {
  const Header h = ReadHeader(m);
  if (h.kind == "packed" && h.h264) DecodeH264(m, h);
}

std::optional<std::vector<cv::Mat>> StreamDecoder::Decode(const FrameMessage& m) {
  const Header h = ReadHeader(m);
  if (h.kind == "cameras") return DecodeMultiviewFrame(rig_, m);
  const PackLayout& l = *layout_;
  // The camera images are kept from frame to frame: only the sent regions change, the rest
  // stays zero (a node's stream sends 3–4% of the cameras' pixels; clearing and allocating
  // whole images each frame cost more than decoding).
  if (cameras_.empty()) {  // the first frame of this layout (ReadHeader clears them when it changes)
    for (const cv::Size& s : l.cameras) cameras_.emplace_back(s, CV_8UC3, cv::Scalar(0, 0, 0));
  }
  auto place = [&](const PackLayout::Region& r, const cv::Mat& band) {
    cv::transpose(band, cameras_[static_cast<size_t>(r.camera)](r.box));
  };
  if (h.h264) {
    const std::optional<cv::Mat> packed = DecodeH264(m, h);
    if (!packed) return std::nullopt;
    for (const PackLayout::Region& r : l.regions) place(r, (*packed)(r.packed_rect()));
    return cameras_;
  }
  // Which region each part fills, checked before any decoding.
  std::vector<int> region_of(m.parts.size(), -1), part_of(l.regions.size(), -1);
  for (size_t k = 0; k < m.parts.size(); ++k) {
    const FramePart& p = m.parts[k];
    size_t r = 0;
    while (r < l.regions.size() && l.regions[r].camera != p.camera) ++r;
    LFD_REQUIRE(r < l.regions.size(), "frame {}: part {} is for camera {}, which the packed layout sends nothing of",
                m.frame_id, k, p.camera);
    LFD_REQUIRE(part_of[r] < 0, "frame {}: camera {} sent twice (part {})", m.frame_id, rig_.cameras[p.camera].name, k);
    part_of[r] = static_cast<int>(k);
    region_of[k] = static_cast<int>(r);
  }
  for (size_t r = 0; r < part_of.size(); ++r) {
    LFD_REQUIRE(part_of[r] >= 0, "frame {}: no region for camera {}", m.frame_id, rig_.cameras[l.regions[r].camera].name);
  }
  DecodeInParallel(m.parts.size(), [&](size_t k) {
    const FramePart& p = m.parts[k];
    const PackLayout::Region& region = l.regions[static_cast<size_t>(region_of[k])];
    place(region, DecodeImageBytes(p, region.packed_rect().size(),
                                   fmt::format("frame {}: camera {} region", m.frame_id, rig_.cameras[p.camera].name)));
  });
  return cameras_;
}


}  // namespace lfd

#include "lfd/transmit/h264_stream.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/imgutils.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <cmath>
#include <vector>

#include "lfd/util/error.h"
#include "lfd/util/parallel.h"

namespace lfd {
namespace {

struct CodecDeleter {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
struct FrameDeleter {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
struct PacketDeleter {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
struct SwsDeleter {
  void operator()(SwsContext* s) const { sws_freeContext(s); }
};

std::string AvError(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buf, sizeof buf);
  return buf;
}

// BGR → YUV 4:2:0 with swscale, in horizontal bands converted in parallel (one context per
// band): swscale is single-threaded, and on 2436×3612 packed frames it took about a third of
// the encoder's time. Bands are whole chroma rows; chroma filtering stops at band edges,
// which changes a few values by a level at most.
class BandedBgrToYuv {
 public:
  BandedBgrToYuv(int w, int h) : h_(h) {
    const int bands = std::max(1, std::min(NumThreads() * 2, h / 64));
    band_h_ = ((h + bands - 1) / bands + 1) & ~1;
    for (int y = 0; y < h; y += band_h_) {
      const int bh = std::min(band_h_, h - y);
      contexts_.emplace_back(sws_getContext(w, bh, AV_PIX_FMT_BGR24, w, bh, AV_PIX_FMT_YUV420P, SWS_BICUBIC,
                                            nullptr, nullptr, nullptr));
      LFD_REQUIRE(contexts_.back() != nullptr, "h264: cannot set up the colour conversion");
    }
  }
  void Convert(const cv::Mat& bgr, AVFrame* yuv) const {
    ParallelFor(static_cast<int64_t>(contexts_.size()), 1, [&](int64_t begin, int64_t end, int) {
      for (int64_t b = begin; b < end; ++b) {
        const int y = static_cast<int>(b) * band_h_, bh = std::min(band_h_, h_ - y);
        const uint8_t* src[1] = {bgr.ptr<uint8_t>(y)};
        const int src_stride[1] = {static_cast<int>(bgr.step[0])};
        uint8_t* dst[3] = {yuv->data[0] + static_cast<ptrdiff_t>(y) * yuv->linesize[0],
                           yuv->data[1] + static_cast<ptrdiff_t>(y / 2) * yuv->linesize[1],
                           yuv->data[2] + static_cast<ptrdiff_t>(y / 2) * yuv->linesize[2]};
        sws_scale(contexts_[static_cast<size_t>(b)].get(), src, src_stride, 0, bh, dst, yuv->linesize);
      }
    });
  }

 private:
  int h_, band_h_ = 0;
  std::vector<std::unique_ptr<SwsContext, SwsDeleter>> contexts_;
};

}  // namespace

struct H264Encoder::Impl {
  int w = 0, h = 0;
  std::unique_ptr<AVCodecContext, CodecDeleter> enc;
  std::unique_ptr<AVFrame, FrameDeleter> yuv{av_frame_alloc()};
  std::unique_ptr<AVPacket, PacketDeleter> packet{av_packet_alloc()};
  std::optional<BandedBgrToYuv> to_yuv;
};

H264Encoder::H264Encoder(int w, int h, const H264Options& o) : impl_(std::make_unique<Impl>()) {
  o.Check();
  LFD_REQUIRE(w > 0 && h > 0 && w % 2 == 0 && h % 2 == 0, "h264: frame size must be even, got {}×{}", w, h);
  av_log_set_level(AV_LOG_ERROR);  // x264's statistics would flood stderr
  const AVCodec* encoder = avcodec_find_encoder_by_name("libx264");
  LFD_REQUIRE(encoder != nullptr, "h264: FFmpeg has no libx264 encoder");
  Impl& m = *impl_;
  m.w = w;
  m.h = h;
  m.enc.reset(avcodec_alloc_context3(encoder));
  AVCodecContext* enc = m.enc.get();
  enc->width = w;
  enc->height = h;
  enc->pix_fmt = AV_PIX_FMT_YUV420P;
  enc->time_base = AVRational{1, static_cast<int>(std::lround(o.fps))};
  enc->framerate = AVRational{static_cast<int>(std::lround(o.fps)), 1};
  enc->gop_size = o.gop;
  enc->max_b_frames = 0;
  av_opt_set(enc->priv_data, "preset", o.preset.c_str(), 0);
  av_opt_set(enc->priv_data, "tune", "zerolatency", 0);
  if (o.bitrate_kbps > 0) {
    enc->bit_rate = static_cast<int64_t>(o.bitrate_kbps) * 1000;
  } else {
    av_opt_set(enc->priv_data, "crf", std::to_string(o.crf).c_str(), 0);
  }
  const int err = avcodec_open2(enc, encoder, nullptr);
  LFD_REQUIRE(err >= 0, "h264: cannot open the encoder: {}", AvError(err));
  m.yuv->format = AV_PIX_FMT_YUV420P;
  m.yuv->width = w;
  m.yuv->height = h;
  LFD_REQUIRE(av_frame_get_buffer(m.yuv.get(), 0) >= 0, "h264: out of memory");
  m.to_yuv.emplace(w, h);
}

H264Encoder::~H264Encoder() = default;

H264Packet H264Encoder::Encode(const cv::Mat& bgr) {
  Impl& m = *impl_;
  LFD_REQUIRE(bgr.type() == CV_8UC3 && bgr.cols == m.w && bgr.rows == m.h,
              "h264: frame {} is {}×{} (type {}), the encoder takes {}×{} colour", pts_, bgr.cols, bgr.rows, bgr.type(),
              m.w, m.h);
  LFD_REQUIRE(av_frame_make_writable(m.yuv.get()) >= 0, "h264: frame buffer");
  m.to_yuv->Convert(bgr, m.yuv.get());
  m.yuv->pts = pts_++;
  m.yuv->pict_type = force_keyframe_ ? AV_PICTURE_TYPE_I : AV_PICTURE_TYPE_NONE;
  m.yuv->key_frame = force_keyframe_ ? 1 : 0;
  force_keyframe_ = false;
  int err = avcodec_send_frame(m.enc.get(), m.yuv.get());
  LFD_REQUIRE(err >= 0, "h264: encoding frame {} failed: {}", m.yuv->pts, AvError(err));
  H264Packet out;
  while ((err = avcodec_receive_packet(m.enc.get(), m.packet.get())) == 0) {
    out.bytes.append(reinterpret_cast<const char*>(m.packet->data), static_cast<size_t>(m.packet->size));
    out.keyframe = out.keyframe || (m.packet->flags & AV_PKT_FLAG_KEY) != 0;
    av_packet_unref(m.packet.get());
  }
  LFD_REQUIRE(err == AVERROR(EAGAIN), "h264: encoding frame {} failed: {}", m.yuv->pts, AvError(err));
  LFD_REQUIRE(!out.bytes.empty(), "h264: the encoder held frame {} back (zero-latency tuning expected)", m.yuv->pts);
  return out;
}

struct H264Decoder::Impl {
  std::unique_ptr<AVCodecContext, CodecDeleter> dec;
  std::unique_ptr<AVFrame, FrameDeleter> frame{av_frame_alloc()};
  std::unique_ptr<AVPacket, PacketDeleter> packet{av_packet_alloc()};
  std::unique_ptr<SwsContext, SwsDeleter> to_bgr;
  int w = 0, h = 0;
  bool flushing = false;

  std::optional<cv::Mat> Receive() {
    const int err = avcodec_receive_frame(dec.get(), frame.get());
    if (err == AVERROR(EAGAIN) || err == AVERROR_EOF) return std::nullopt;
    LFD_REQUIRE(err >= 0, "h264: decoding failed: {}", AvError(err));
    const int fw = frame->width, fh = frame->height;
    if (!to_bgr || fw != w || fh != h) {
      w = fw;
      h = fh;
      to_bgr.reset(sws_getContext(w, h, static_cast<AVPixelFormat>(frame->format), w, h, AV_PIX_FMT_BGR24, SWS_BICUBIC,
                                  nullptr, nullptr, nullptr));
      LFD_REQUIRE(to_bgr != nullptr, "h264: cannot convert a {}×{} decoded frame to BGR", w, h);
    }
    // swscale's SIMD output writes whole vectors, past the end of a row of BGR24 (found when
    // the packed width changed: the heap after the last row was overwritten — invisible to
    // ASan and valgrind, as swscale is not instrumented and valgrind's CPU lacks its SIMD
    // path): decode into a buffer with spare columns and rows, and keep the w × h view.
    cv::Mat buffer(h + 2, w + 32, CV_8UC3);
    uint8_t* dst[1] = {buffer.data};
    const int dst_stride[1] = {static_cast<int>(buffer.step[0])};
    sws_scale(to_bgr.get(), frame->data, frame->linesize, 0, h, dst, dst_stride);
    av_frame_unref(frame.get());
    return buffer(cv::Rect(0, 0, w, h));
  }
};

H264Decoder::H264Decoder() : impl_(std::make_unique<Impl>()) {
  av_log_set_level(AV_LOG_ERROR);
  const AVCodec* decoder = avcodec_find_decoder(AV_CODEC_ID_H264);
  LFD_REQUIRE(decoder != nullptr, "h264: FFmpeg has no H.264 decoder");
  impl_->dec.reset(avcodec_alloc_context3(decoder));
  impl_->dec->flags |= AV_CODEC_FLAG_LOW_DELAY;  // a frame out for each packet in
  impl_->dec->thread_count = 1;                  // frame threading would hold frames back
  const int err = avcodec_open2(impl_->dec.get(), decoder, nullptr);
  LFD_REQUIRE(err >= 0, "h264: cannot open the decoder: {}", AvError(err));
}

H264Decoder::~H264Decoder() = default;

std::optional<cv::Mat> H264Decoder::Decode(std::string_view bytes) {
  Impl& m = *impl_;
  LFD_REQUIRE(!m.flushing, "h264: a packet after the decoder was flushed");
  LFD_REQUIRE(!bytes.empty() && bytes.size() < (size_t{1} << 30), "h264: a packet of {} bytes; expected 1 byte … 1 GB", bytes.size());
  LFD_REQUIRE(av_new_packet(m.packet.get(), static_cast<int>(bytes.size())) == 0, "h264: out of memory");
  std::copy(bytes.begin(), bytes.end(), reinterpret_cast<char*>(m.packet->data));
  const int err = avcodec_send_packet(m.dec.get(), m.packet.get());
  av_packet_unref(m.packet.get());
  LFD_REQUIRE(err >= 0, "h264: the decoder refused a packet of {} bytes: {}", bytes.size(), AvError(err));
  return m.Receive();
}

std::optional<cv::Mat> H264Decoder::Flush() {
  Impl& m = *impl_;
  if (!m.flushing) {
    avcodec_send_packet(m.dec.get(), nullptr);
    m.flushing = true;
  }
  return m.Receive();
}

}  // namespace lfd

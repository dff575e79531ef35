#include "lfd/transmit/video_coding.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/imgutils.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <cmath>
#include <memory>

#include <opencv2/imgcodecs.hpp>

#include "lfd/util/psnr.h"
#include "lfd/util/check.h"
#include "lfd/util/error.h"
#include "lfd/util/parallel.h"
#include "lfd/util/timer.h"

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

const std::vector<std::string>& X264Presets() {
  static const std::vector<std::string> presets = {"ultrafast", "superfast", "veryfast", "faster",  "fast",
                                                   "medium",    "slow",      "slower",   "veryslow"};
  return presets;
}

void H264Options::Check() const {
  LFD_REQUIRE(crf >= 0 && crf <= 51, "h264: crf must be 0…51, got {}", crf);
  LFD_REQUIRE(bitrate_kbps >= 0, "h264: bitrate must be ≥ 0, got {}", bitrate_kbps);
  LFD_REQUIRE(gop >= 1, "h264: gop must be ≥ 1, got {}", gop);
  LFD_REQUIRE(fps > 0, "h264: fps must be positive, got {}", fps);
  const std::vector<std::string>& presets = X264Presets();
  if (std::find(presets.begin(), presets.end(), preset) == presets.end()) {
    std::string names;
    for (const std::string& p : presets) names += (names.empty() ? "" : ", ") + p;
    ThrowInputError("h264: preset must be one of {}; got \"{}\"", names, preset);
  }
}

CodingReport EncodeDecodeH264(const std::vector<cv::Mat>& frames, const H264Options& o, std::vector<cv::Mat>* decoded_frames) {
  if (decoded_frames) decoded_frames->clear();
  o.Check();
  LFD_REQUIRE(!frames.empty(), "h264: no frames");
  const int w = frames[0].cols, h = frames[0].rows;
  LFD_REQUIRE(w % 2 == 0 && h % 2 == 0 && w > 0, "h264: frame size must be even, got {}×{}", w, h);
  for (const cv::Mat& f : frames) {
    LFD_REQUIRE(f.type() == CV_8UC3 && f.cols == w && f.rows == h, "h264: every frame must be {}×{} colour", w, h);
  }
  av_log_set_level(AV_LOG_ERROR);  // x264's statistics would flood stderr
  const AVCodec* encoder = avcodec_find_encoder_by_name("libx264");
  LFD_REQUIRE(encoder != nullptr, "h264: FFmpeg has no libx264 encoder");
  std::unique_ptr<AVCodecContext, CodecDeleter> enc(avcodec_alloc_context3(encoder));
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
  int err = avcodec_open2(enc.get(), encoder, nullptr);
  LFD_REQUIRE(err >= 0, "h264: cannot open the encoder: {}", AvError(err));

  const AVCodec* decoder = avcodec_find_decoder(AV_CODEC_ID_H264);
  LFD_REQUIRE(decoder != nullptr, "h264: FFmpeg has no H.264 decoder");
  std::unique_ptr<AVCodecContext, CodecDeleter> dec(avcodec_alloc_context3(decoder));
  err = avcodec_open2(dec.get(), decoder, nullptr);
  LFD_REQUIRE(err >= 0, "h264: cannot open the decoder: {}", AvError(err));

  const BandedBgrToYuv to_yuv(w, h);
  std::unique_ptr<SwsContext, SwsDeleter> to_bgr(sws_getContext(w, h, AV_PIX_FMT_YUV420P, w, h, AV_PIX_FMT_BGR24,
                                                                SWS_BICUBIC, nullptr, nullptr, nullptr));
  std::unique_ptr<AVFrame, FrameDeleter> yuv(av_frame_alloc()), decoded(av_frame_alloc());
  yuv->format = AV_PIX_FMT_YUV420P;
  yuv->width = w;
  yuv->height = h;
  LFD_REQUIRE(av_frame_get_buffer(yuv.get(), 0) >= 0, "h264: out of memory");
  std::unique_ptr<AVPacket, PacketDeleter> packet(av_packet_alloc());

  CodingReport report;
  double psnr_sum = 0;
  int decoded_count = 0;
  double encode_seconds = 0;
  auto drain_decoder = [&] {
    while (avcodec_receive_frame(dec.get(), decoded.get()) == 0) {
      // swscale's SIMD output writes whole vectors, past the end of a row of BGR24 (found when
      // the packed width changed: the heap after the last row was overwritten — invisible to
      // ASan and valgrind, as swscale is not instrumented and valgrind's CPU lacks its SIMD
      // path): decode into a buffer with spare columns and rows, and keep the w × h view.
      cv::Mat buffer(h + 2, w + 32, CV_8UC3);
      cv::Mat bgr = buffer(cv::Rect(0, 0, w, h));
      uint8_t* dst[1] = {buffer.data};
      const int dst_stride[1] = {static_cast<int>(buffer.step[0])};
      sws_scale(to_bgr.get(), decoded->data, decoded->linesize, 0, h, dst, dst_stride);
      LFD_CHECK_LT(decoded_count, static_cast<int>(frames.size()));
      // PSNR over all channels (SSIM would cost seconds per large packed frame).
      const double mse = cv::norm(frames[static_cast<size_t>(decoded_count)], bgr, cv::NORM_L2SQR) /
                         static_cast<double>(bgr.total() * 3);
      psnr_sum += PsnrFromMse(mse);
      ++decoded_count;
      if (decoded_frames) decoded_frames->push_back(std::move(bgr));
    }
  };
  auto drain_encoder = [&] {
    while (true) {
      Timer t;
      const int r = avcodec_receive_packet(enc.get(), packet.get());
      encode_seconds += t.ElapsedSeconds();
      if (r != 0) break;
      report.frame_bytes.push_back(packet->size);
      LFD_REQUIRE(avcodec_send_packet(dec.get(), packet.get()) >= 0, "h264: the decoder refused a packet");
      av_packet_unref(packet.get());
      drain_decoder();
    }
  };
  for (size_t i = 0; i < frames.size(); ++i) {
    Timer t;
    LFD_REQUIRE(av_frame_make_writable(yuv.get()) >= 0, "h264: frame buffer");
    to_yuv.Convert(frames[i], yuv.get());
    yuv->pts = static_cast<int64_t>(i);
    err = avcodec_send_frame(enc.get(), yuv.get());
    encode_seconds += t.ElapsedSeconds();
    LFD_REQUIRE(err >= 0, "h264: encoding frame {} failed: {}", i, AvError(err));
    drain_encoder();
  }
  avcodec_send_frame(enc.get(), nullptr);
  drain_encoder();
  avcodec_send_packet(dec.get(), nullptr);
  drain_decoder();

  report.frames = static_cast<int>(frames.size());
  double total = 0;
  for (int b : report.frame_bytes) total += b;
  report.coded_bytes_per_frame = total / report.frames;
  report.bitrate_mbps = report.coded_bytes_per_frame * 8.0 * o.fps / 1e6;
  report.psnr_whole_frame_db = decoded_count > 0 ? psnr_sum / decoded_count : 0.0;
  report.encode_fps = encode_seconds > 0 ? report.frames / encode_seconds : 0.0;
  LFD_REQUIRE(decoded_count == report.frames, "h264: decoded {} of {} frames", decoded_count, report.frames);
  return report;
}

size_t JpegBytes(const std::vector<cv::Mat>& images, int quality) {
  size_t total = 0;
  std::vector<uchar> bytes;
  for (const cv::Mat& m : images) {
    cv::imencode(".jpg", m, bytes, {cv::IMWRITE_JPEG_QUALITY, quality});
    total += bytes.size();
  }
  return total;
}

}  // namespace lfd

#include "lfd/cluster/frame_codec.h"

#include <csetjmp>
#include <cstdio>
#include <cstring>

#include <fmt/format.h>
#include <jpeglib.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <png.h>

#include "lfd/util/error.h"
#include "lfd/util/json.h"
#include "lfd/util/parallel.h"

namespace lfd {
namespace {

// PNG and JPEG parts are decoded by libpng and libjpeg directly rather than through
// cv::imdecode: the header is read first, so that a part declaring any other size than its
// camera's (a hostile 100000×100000 PNG) is refused by name before anything is allocated — a
// part's size is known exactly, which is stricter than the 16384² bound image files get
// (util/image_io.h) — and the libraries' own messages come back as the error's text instead of
// reaching stderr (OpenCV lets libpng print "libpng error: …" and libjpeg "Corrupt JPEG
// data: …").

bool StartsWith(const std::string& bytes, std::string_view magic) { return bytes.compare(0, magic.size(), magic) == 0; }

cv::Mat DecodePngPart(const std::string& bytes, cv::Size size, const std::string& what) {
  LFD_REQUIRE(StartsWith(bytes, "\x89PNG\r\n\x1a\n"), "{} png part does not decode: it does not start with PNG's signature", what);
  // The simplified API keeps errors and warnings in image.message; it never prints them.
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, bytes.data(), bytes.size())) {
    ThrowInputError("{} png part does not decode: {}", what, image.message);
  }
  if (image.width != static_cast<png_uint_32>(size.width) || image.height != static_cast<png_uint_32>(size.height)) {
    const std::string declared = fmt::format("{}×{}", image.width, image.height);
    png_image_free(&image);
    ThrowInputError("{} png part declares a {} image, expected {}×{}", what, declared, size.width, size.height);
  }
  image.format = PNG_FORMAT_BGR;
  cv::Mat im(size, CV_8UC3, cv::Scalar::all(0));  // the background of a part with alpha: black
  // png_image_finish_read frees what begin_read allocated, whether it succeeds or not.
  if (!png_image_finish_read(&image, nullptr, im.data, static_cast<png_int_32>(im.step[0]), nullptr)) {
    ThrowInputError("{} png part does not decode: {}", what, image.message);
  }
  return im;
}

// libjpeg reports errors through error_exit, which must not return: it jumps back to
// ReadJpeg's setjmp with the message kept. Its warnings ("Corrupt JPEG data: …", "Premature end
// of JPEG file") mean damaged image data, which libjpeg fills in and OpenCV would show: here the
// first is kept and the part refused.
struct JpegError {
  jpeg_error_mgr manager;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
  bool warned;
};

void JpegErrorExit(j_common_ptr cinfo) {
  JpegError* e = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, e->message);
  std::longjmp(e->jump, 1);
}

void JpegMessage(j_common_ptr cinfo, int level) {
  JpegError* e = reinterpret_cast<JpegError*>(cinfo->err);
  if (level >= 0 || e->warned) return;  // trace messages; later warnings
  (*cinfo->err->format_message)(cinfo, e->message);
  e->warned = true;
}

enum class JpegResult { kDecoded, kError, kOtherSize };

// Only plain C objects live between setjmp and a longjmp here (no destructor is skipped).
JpegResult ReadJpeg(const std::string& bytes, cv::Mat* out, JpegError* error, unsigned* width, unsigned* height) {
  jpeg_decompress_struct cinfo;
  cinfo.err = jpeg_std_error(&error->manager);
  error->manager.error_exit = JpegErrorExit;
  error->manager.emit_message = JpegMessage;
  error->message[0] = '\0';
  error->warned = false;
  jpeg_create_decompress(&cinfo);
  if (setjmp(error->jump)) {
    jpeg_destroy_decompress(&cinfo);
    return JpegResult::kError;
  }
  jpeg_mem_src(&cinfo, reinterpret_cast<const unsigned char*>(bytes.data()), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&cinfo, TRUE);
  *width = cinfo.image_width;
  *height = cinfo.image_height;
  if (cinfo.image_width != static_cast<JDIMENSION>(out->cols) || cinfo.image_height != static_cast<JDIMENSION>(out->rows)) {
    jpeg_destroy_decompress(&cinfo);
    return JpegResult::kOtherSize;
  }
  cinfo.out_color_space = JCS_EXT_BGR;  // libjpeg-turbo's, as OpenCV asks for
  jpeg_start_decompress(&cinfo);
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = out->ptr<JSAMPLE>(static_cast<int>(cinfo.output_scanline));
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return JpegResult::kDecoded;
}

cv::Mat DecodeJpegPart(const std::string& bytes, cv::Size size, const std::string& what) {
  LFD_REQUIRE(StartsWith(bytes, "\xff\xd8\xff"), "{} jpeg part does not decode: it does not start with JPEG's SOI marker", what);
  cv::Mat im(size, CV_8UC3, cv::Scalar::all(0));
  JpegError error;
  unsigned width = 0, height = 0;
  switch (ReadJpeg(bytes, &im, &error, &width, &height)) {
    case JpegResult::kDecoded:
      if (error.warned) ThrowInputError("{} jpeg part is damaged: {}", what, error.message);
      return im;
    case JpegResult::kOtherSize:
      ThrowInputError("{} jpeg part declares a {}×{} image, expected {}×{}", what, width, height, size.width, size.height);
    case JpegResult::kError: break;
  }
  ThrowInputError("{} jpeg part does not decode: {}", what, error.message);
}

}  // namespace

void FrameCodingOptions::Check() const {
  LFD_REQUIRE(codec != FrameCodec::kH264, "frame coding: h264 is the packed path's, not a per-camera codec");
  LFD_REQUIRE(jpeg_quality >= 1 && jpeg_quality <= 100, "frame coding: jpeg_quality {} must be 1…100", jpeg_quality);
}

std::string EncodeImageBytes(const cv::Mat& im, FrameCodec codec, int jpeg_quality, const std::string& what) {
  if (codec == FrameCodec::kRaw) {
    const cv::Mat cont = im.isContinuous() ? im : im.clone();
    return std::string(reinterpret_cast<const char*>(cont.data), cont.total() * cont.elemSize());
  }
  LFD_REQUIRE(codec == FrameCodec::kJpeg || codec == FrameCodec::kPng, "{}: {} codes frames, not single images; expected raw, jpeg or png", what,
              FrameCodecName(codec));
  std::vector<uint8_t> buf;
  const bool jpeg = codec == FrameCodec::kJpeg;
  LFD_REQUIRE(cv::imencode(jpeg ? ".jpg" : ".png", im, buf,
                           jpeg ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, jpeg_quality} : std::vector<int>{}),
              "{} could not be encoded as {}", what, FrameCodecName(codec));
  return std::string(buf.begin(), buf.end());
}

cv::Mat DecodeImageBytes(const FramePart& p, cv::Size size, const std::string& what) {
  cv::Mat im;
  if (p.codec == FrameCodec::kRaw) {
    const size_t expected = static_cast<size_t>(size.area()) * 3;
    LFD_REQUIRE(p.bytes.size() == expected, "{} raw part is {} bytes, expected {} ({}×{} BGR)", what, p.bytes.size(),
                expected, size.width, size.height);
    im = cv::Mat(size, CV_8UC3);
    std::memcpy(im.data, p.bytes.data(), expected);
  } else if (p.codec == FrameCodec::kJpeg) {
    im = DecodeJpegPart(p.bytes, size, what);
  } else if (p.codec == FrameCodec::kPng) {
    im = DecodePngPart(p.bytes, size, what);
  } else {
    ThrowInputError("{} part is {}; expected raw, jpeg or png for a single image", what, FrameCodecName(p.codec));
  }
  LFD_REQUIRE(im.size() == size, "{} decoded to {}×{}, expected {}×{}", what, im.cols, im.rows, size.width, size.height);
  return im;
}

void DecodeInParallel(size_t count, const std::function<void(size_t)>& decode) {
  std::vector<std::string> errors(count);
  ParallelFor(static_cast<int64_t>(count), 1, [&](int64_t begin, int64_t end, int) {
    for (int64_t k = begin; k < end; ++k) {
      try {
        decode(static_cast<size_t>(k));
      } catch (const std::exception& e) {
        errors[static_cast<size_t>(k)] = e.what();
      }
    }
  });
  for (const std::string& e : errors) {
    if (!e.empty()) throw InputError(e);
  }
}

FrameMessage EncodeMultiviewFrame(const Rig& rig, const std::vector<cv::Mat>& cameras, uint64_t frame_id,
                                  int64_t capture_time_ns, const FrameCodingOptions& o) {
  o.Check();
  LFD_REQUIRE(cameras.size() == rig.cameras.size(), "frame {}: {} images for rig {}'s {} cameras", frame_id,
              cameras.size(), rig.name, rig.cameras.size());
  FrameMessage m;
  m.frame_id = frame_id;
  m.capture_time_ns = capture_time_ns;
  nlohmann::json sizes = nlohmann::json::array();
  for (size_t c = 0; c < cameras.size(); ++c) {
    const cv::Mat& im = cameras[c];
    LFD_REQUIRE(im.type() == CV_8UC3 && im.cols == rig.cameras[c].width && im.rows == rig.cameras[c].height,
                "frame {}: camera {} image is {}×{} (type {}), expected {}×{} 8-bit BGR", frame_id, rig.cameras[c].name,
                im.cols, im.rows, im.type(), rig.cameras[c].width, rig.cameras[c].height);
    m.parts.push_back({static_cast<uint16_t>(c), o.codec,
                       EncodeImageBytes(im, o.codec, o.jpeg_quality,
                                        fmt::format("frame {}: camera {}", frame_id, rig.cameras[c].name))});
    sizes.push_back({im.cols, im.rows});
  }
  m.layout_json = nlohmann::json{{"kind", "cameras"}, {"rig", rig.name}, {"sizes", sizes}}.dump();
  return m;
}

void CheckMultiviewLayout(const Rig& rig, const FrameMessage& m) {
  const JsonValue j = JsonValue::Parse(m.layout_json, fmt::format("frame {} layout", m.frame_id));
  if (!j.IsObject()) j.Fail("an object");
  j.ExpectOnlyKeys({"kind", "rig", "sizes", "session"});
  if (j.Get("kind").AsString() != "cameras") j.Get("kind").Fail("\"cameras\"");
  j.Get("rig").AsString();
  if (j.Has("session")) ParseStreamSession(j.Get("session"));
  const JsonValue sizes = j.Get("sizes");
  if (!sizes.IsArray() || sizes.Size() != rig.cameras.size()) {
    sizes.Fail(fmt::format("{} sizes [width, height], one per camera of rig {}", rig.cameras.size(), rig.name));
  }
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    const JsonValue s = sizes.At(c);
    const auto [width, height] = s.AsResolution();
    if (width != rig.cameras[c].width || height != rig.cameras[c].height) {
      s.FailMessage(fmt::format("camera {} is {}×{} here, rig {} says {}×{}", rig.cameras[c].name, width, height, rig.name,
                                rig.cameras[c].width, rig.cameras[c].height));
    }
  }
}

uint64_t ParseStreamSession(const JsonValue& session) {
  const std::string text = session.AsString();
  const bool hex = text.size() == 16 && text.find_first_not_of("0123456789abcdef") == std::string::npos;
  if (!hex) session.Fail("a session id of 16 lower-case hexadecimal digits");
  return std::stoull(text, nullptr, 16);
}

std::vector<cv::Mat> DecodeMultiviewFrame(const Rig& rig, const FrameMessage& m) {
  CheckMultiviewLayout(rig, m);
  std::vector<cv::Mat> out(rig.cameras.size());
  std::vector<bool> sent(rig.cameras.size(), false);
  for (size_t k = 0; k < m.parts.size(); ++k) {
    const FramePart& p = m.parts[k];
    LFD_REQUIRE(p.camera < out.size(), "frame {}: part {} is for camera {}, rig {} has {}", m.frame_id, k, p.camera,
                rig.name, out.size());
    LFD_REQUIRE(!sent[p.camera], "frame {}: camera {} sent twice (part {})", m.frame_id, p.camera, k);
    sent[p.camera] = true;
  }
  for (size_t c = 0; c < out.size(); ++c) {
    LFD_REQUIRE(sent[c], "frame {}: no image for camera {}", m.frame_id, rig.cameras[c].name);
  }
  DecodeInParallel(m.parts.size(), [&](size_t k) {
    const FramePart& p = m.parts[k];
    const Camera& cam = rig.cameras[p.camera];
    out[p.camera] = DecodeImageBytes(p, {cam.width, cam.height}, fmt::format("frame {}: camera {}", m.frame_id, cam.name));
  });
  return out;
}

}  // namespace lfd

#include "lfd/util/image_io.h"

#include <cctype>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lfd/util/error.h"
#include "lfd/util/file_io.h"
#include "lfd/util/output_files.h"

namespace lfd {
namespace {

void Encode(const std::filesystem::path& file, const char* ext, const cv::Mat& image,
            const std::vector<int>& params = {}) {
  std::vector<uchar> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(ext, image, bytes, params);
  } catch (const cv::Exception& e) {
    ThrowInputError("{}: cannot encode image: {}", file.string(), e.err);
  }
  if (!ok) ThrowInputError("{}: cannot encode image as {}", file.string(), ext);
  WriteFileAtomic(file, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace

void WritePng(const std::filesystem::path& file, const cv::Mat& image) { Encode(file, ".png", image); }

void WriteJpeg(const std::filesystem::path& file, const cv::Mat& image, int quality) {
  Encode(file, ".jpg", image, {cv::IMWRITE_JPEG_QUALITY, quality});
}

void WritePicture(const std::filesystem::path& file, const cv::Mat& image) {
  const std::string ext = file.extension().string();
  if (ext == ".jpg" || ext == ".jpeg") return WriteJpeg(file, image);
  LFD_REQUIRE(ext == ".png", "{}: expected a .png, .jpg or .jpeg file name", file.string());
  WritePng(file, image);
}

void WritePfm(const std::filesystem::path& file, const cv::Mat& depth) {
  LFD_REQUIRE(depth.type() == CV_32FC1, "{}: depth must be one float channel", file.string());
  Encode(file, ".pfm", depth);
}

cv::Mat ReadImage(const std::filesystem::path& file, int flags) {
  return DecodeImage(ReadTextFile(file, kImageFileBound), file.string(), flags);
}

namespace {

// The formats lfd reads images in: PNG, JPEG, PFM, and the plain PPM/PGM and BMP a camera tool
// may write. OpenCV's decoder would also take DICOM, TIFF, JPEG 2000, OpenEXR, … each with its
// own parser (a fuzzed "PFM" that OpenCV took for DICOM made gdcm allocate 3 GB), so the rest
// are refused by their first bytes.
bool IsReadFormat(std::string_view b) {
  auto starts = [&](std::string_view magic) { return b.substr(0, magic.size()) == magic; };
  // Each exactly as the OpenCV decoder for it recognises it, so that decoder takes the file (a
  // "P5" not followed by white space was passed on to gdcm's DICOM reader, fuzzing found).
  const bool pnm = b.size() > 2 && b[0] == 'P' && (b[1] == '5' || b[1] == '6') && std::isspace(static_cast<unsigned char>(b[2]));
  const bool pfm = b.size() > 2 && b[0] == 'P' && (b[1] == 'F' || b[1] == 'f') && std::isspace(static_cast<unsigned char>(b[2]));
  return starts("\x89PNG\r\n\x1a\n") || starts("\xff\xd8\xff") || pnm || pfm || starts("BM");
}

// The size an image's header declares, read before OpenCV allocates it: OpenCV's own bound
// (OPENCV_IO_MAX_IMAGE_PIXELS, 2^30 pixels, read when the library loads) lets a 60-byte PFM
// ask for 3.5 GB, fuzzing found. {0, 0} where the header is too short or unreadable (OpenCV
// then refuses the file itself).
std::pair<int64_t, int64_t> DeclaredSize(std::string_view b) {
  auto be16 = [&](size_t i) { return i + 1 < b.size() ? (int64_t{uint8_t(b[i])} << 8) | uint8_t(b[i + 1]) : 0; };
  auto be32 = [&](size_t i) { return (be16(i) << 16) | be16(i + 2); };
  auto le32 = [&](size_t i) {
    if (i + 3 >= b.size()) return int64_t{0};
    return int64_t{static_cast<int32_t>(uint32_t(uint8_t(b[i])) | uint32_t(uint8_t(b[i + 1])) << 8 |
                                        uint32_t(uint8_t(b[i + 2])) << 16 | uint32_t(uint8_t(b[i + 3])) << 24)};
  };
  if (b[0] == '\x89') return {be32(16), be32(20)};                      // PNG IHDR
  if (b[0] == 'B') return {le32(18), std::abs(le32(22))};                // BMP info header
  if (b[0] == 'P') {  // PFM, PGM, PPM: "P? width height": strictly, so that OpenCV reads the same
    int64_t size[2] = {0, 0};
    size_t i = 2;
    for (int k = 0; k < 2; ++k) {
      while (i < b.size() && (std::isspace(static_cast<unsigned char>(b[i])) || b[i] == '#')) {
        if (b[i] == '#') {
          while (i < b.size() && b[i] != '\n') ++i;
        } else {
          ++i;
        }
      }
      const size_t start = i;
      while (i < b.size() && std::isdigit(static_cast<unsigned char>(b[i])) && i - start < 9) {
        size[k] = size[k] * 10 + (b[i] - '0');
        ++i;
      }
      if (i == start || i >= b.size() || !std::isspace(static_cast<unsigned char>(b[i]))) return {-1, -1};
    }
    return {size[0], size[1]};
  }
  for (size_t i = 2; i + 8 < b.size();) {  // JPEG: walk the markers to the frame header
    if (uint8_t(b[i]) != 0xff) return {0, 0};
    const int marker = uint8_t(b[i + 1]);
    if (marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc) {
      return {be16(i + 7), be16(i + 5)};
    }
    i += 2 + static_cast<size_t>(be16(i + 2));
  }
  return {0, 0};
}

// Declared sizes above this are refused (16384², the largest side lfd accepts anywhere).
constexpr int64_t kMaxImagePixels = int64_t{16384} * 16384;

// PFM read here, from memory: OpenCV's PFM decoder cannot read a buffer, so cv::imdecode
// writes it to a /tmp/__opencv_temp.* file first and, when the decoder then throws on a
// malformed file, never removes it (fuzzing left tens of thousands). "PF" (RGB) or "Pf"
// (grey), width, height, scale (negative: little-endian), one white-space byte, then the
// floats, rows bottom to top. Colour comes back BGR, as OpenCV gives it.
cv::Mat DecodePfm(std::string_view b, const std::string& source, int64_t w, int64_t h) {
  const int channels = b[1] == 'F' ? 3 : 1;
  size_t i = 2;
  for (int field = 0; field < 3; ++field) {  // width, height, scale: skip to the end of each
    while (i < b.size() && std::isspace(static_cast<unsigned char>(b[i]))) ++i;
    while (i < b.size() && !std::isspace(static_cast<unsigned char>(b[i]))) ++i;
  }
  const size_t scale_end = i;
  size_t scale_start = scale_end;
  while (scale_start > 0 && !std::isspace(static_cast<unsigned char>(b[scale_start - 1]))) --scale_start;
  const std::string scale_text(b.substr(scale_start, scale_end - scale_start));
  char* end = nullptr;
  const double scale = std::strtod(scale_text.c_str(), &end);
  if (scale_text.empty() || end != scale_text.c_str() + scale_text.size() || !std::isfinite(scale) || scale == 0.0) {
    ThrowInputError("{}: PFM scale \"{}\": expected a non-zero number", source, scale_text);
  }
  if (i >= b.size()) ThrowInputError("{}: PFM header ends without its data", source);
  ++i;  // the single white-space byte before the data
  const size_t bytes = static_cast<size_t>(w) * static_cast<size_t>(h) * static_cast<size_t>(channels) * 4;
  if (w <= 0 || h <= 0) ThrowInputError("{}: PFM size {}×{}: expected positive", source, w, h);
  if (b.size() - i < bytes) {
    ThrowInputError("{}: PFM data truncated: {}×{}×{} floats need {} bytes, the file has {}", source, w, h, channels,
                    bytes, b.size() - i);
  }
  const bool little = scale < 0;
  cv::Mat image(static_cast<int>(h), static_cast<int>(w), CV_32FC(channels));
  const auto* src = reinterpret_cast<const uint8_t*>(b.data() + i);
  for (int y = 0; y < image.rows; ++y) {
    float* row = image.ptr<float>(image.rows - 1 - y);
    for (int k = 0; k < image.cols * channels; ++k, src += 4) {
      const uint32_t u = little ? uint32_t(src[0]) | uint32_t(src[1]) << 8 | uint32_t(src[2]) << 16 | uint32_t(src[3]) << 24
                                : uint32_t(src[3]) | uint32_t(src[2]) << 8 | uint32_t(src[1]) << 16 | uint32_t(src[0]) << 24;
      std::memcpy(&row[k], &u, 4);
    }
    if (channels == 3) {
      for (int x = 0; x < image.cols; ++x) std::swap(row[3 * x], row[3 * x + 2]);
    }
  }
  return image;
}

// What the flags ask of a float image (as cv::imdecode would give it).
cv::Mat ApplyReadFlags(cv::Mat image, int flags) {
  if (flags == cv::IMREAD_UNCHANGED) return image;
  if ((flags & cv::IMREAD_COLOR) && image.channels() == 1) cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
  if (!(flags & cv::IMREAD_COLOR) && image.channels() == 3) cv::cvtColor(image, image, cv::COLOR_BGR2GRAY);
  if (!(flags & cv::IMREAD_ANYDEPTH)) image.convertTo(image, CV_8U, 255.0);
  return image;
}

}  // namespace

cv::Mat DecodeImage(std::string_view bytes, const std::string& source, int flags) {
  if (bytes.empty()) ThrowInputError("{}: empty file, expected an image", source);
  if (!IsReadFormat(bytes)) ThrowInputError("{}: not a PNG, JPEG, PFM, PPM/PGM or BMP image", source);
  const auto [w, h] = DeclaredSize(bytes);
  if (w < 0 || h < 0) ThrowInputError("{}: malformed image header (expected width and height)", source);
  if (w > 65535 || h > 65535 || w * h > kMaxImagePixels) {
    ThrowInputError("{}: the header declares a {}×{} image; expected at most {} pixels", source, w, h, kMaxImagePixels);
  }
  if (bytes.size() > static_cast<size_t>(INT32_MAX)) ThrowInputError("{}: larger than 2 GB", source);
  if (bytes[0] == 'P' && (bytes[1] == 'F' || bytes[1] == 'f')) return ApplyReadFlags(DecodePfm(bytes, source, w, h), flags);
  cv::Mat image;
  try {
    image = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())), flags);
  } catch (const cv::Exception& e) {
    ThrowInputError("{}: not a readable image: {}", source, e.err);
  }
  if (image.empty()) ThrowInputError("{}: not a readable image", source);
  return image;
}

}  // namespace lfd

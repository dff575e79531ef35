#include "lfd/util/image_io.h"

#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "lfd/util/error.h"
#include "lfd/util/file_io.h"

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

cv::Mat ReadImage(const std::filesystem::path& file, int flags) { return DecodeImage(ReadTextFile(file), file.string(), flags); }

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

// OpenCV's own bound on decoded images (pixels), lowered from its 2^30 to 2^28 — a 16384² image,
// the largest side lfd accepts — so that a header cannot demand gigabytes. Set before any image
// is decoded; a value the user set is kept.
const bool kImageLimitSet = [] {
  setenv("OPENCV_IO_MAX_IMAGE_PIXELS", "268435456", 0);
  return true;
}();

}  // namespace

cv::Mat DecodeImage(std::string_view bytes, const std::string& source, int flags) {
  (void)kImageLimitSet;
  if (bytes.empty()) ThrowInputError("{}: empty file, expected an image", source);
  if (!IsReadFormat(bytes)) ThrowInputError("{}: not a PNG, JPEG, PFM, PPM/PGM or BMP image", source);
  if (bytes.size() > static_cast<size_t>(INT32_MAX)) ThrowInputError("{}: larger than 2 GB", source);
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

#include "lfd/emulate/video_writer.h"

#include <fmt/format.h>
#include <opencv2/videoio.hpp>

#include "lfd/util/error.h"
#include "lfd/util/output_files.h"

namespace lfd {

void WriteMp4(const std::filesystem::path& file, const std::vector<cv::Mat>& frames, double fps) {
  LFD_REQUIRE(!frames.empty(), "{}: no frames to write", file.string());
  const cv::Size size = frames.front().size();
  for (const cv::Mat& f : frames) {
    LFD_REQUIRE(f.type() == CV_8UC3 && f.size() == size, "{}: frames must all be {}×{} colour images",
                file.string(), size.width, size.height);
  }
  std::error_code ec;
  const auto temp = TemporaryPathBeside(file, ".mp4");
  cv::VideoWriter writer;
  // H.264 needs even sizes.
  const cv::Size even(size.width & ~1, size.height & ~1);
  bool opened = false;
  try {
    opened = writer.open(temp.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps, even);
  } catch (const cv::Exception& e) {
    opened = false;
  }
  if (!opened) {
    std::filesystem::remove(temp, ec);
    ThrowInputError("{}: cannot open an H.264 encoder (FFmpeg with libx264) for {}×{}", file.string(), even.width,
                    even.height);
  }
  for (const cv::Mat& f : frames) writer.write(even == size ? f : f(cv::Rect(0, 0, even.width, even.height)));
  writer.release();
  if (!std::filesystem::exists(temp, ec) || std::filesystem::file_size(temp, ec) == 0) {
    std::filesystem::remove(temp, ec);
    ThrowInputError("{}: the encoder wrote nothing", file.string());
  }
  MoveIntoPlace(temp, file);
}

}  // namespace lfd

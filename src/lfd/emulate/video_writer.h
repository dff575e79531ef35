#pragma once
// Writing an image sequence as an H.264 MP4 through FFmpeg's libraries (OpenCV's FFmpeg
// backend with libx264), atomically (temporary file, then rename).

#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

namespace lfd {

// frames: CV_8UC3, all the same size. Throws InputError naming the file when the encoder
// cannot be opened or a frame does not fit.
void WriteMp4(const std::filesystem::path& file, const std::vector<cv::Mat>& frames, double fps = 25.0);

}  // namespace lfd

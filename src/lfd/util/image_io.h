#pragma once
// Image files: PNG for 8-bit colour (JPEG for pictures in docs), PFM for float depth (standard PFM, rows stored bottom
// to top, as OpenCV reads and writes it). Writes are atomic (file_io.h).

#include <filesystem>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

namespace lfd {

void WritePng(const std::filesystem::path& file, const cv::Mat& image);
void WriteJpeg(const std::filesystem::path& file, const cv::Mat& image, int quality = 90);
// PNG or JPEG by the file's extension (.png, .jpg, .jpeg); InputError for any other.
void WritePicture(const std::filesystem::path& file, const cv::Mat& image);
void WritePfm(const std::filesystem::path& file, const cv::Mat& depth);  // CV_32F, 1 channel
// Throws InputError naming the file when it is missing, not a regular file, larger than
// kImageFileBound (file_io.h) or not a readable image.
cv::Mat ReadImage(const std::filesystem::path& file, int flags);
// The same from the file's bytes (`source` names them in errors).
cv::Mat DecodeImage(std::string_view bytes, const std::string& source, int flags);

}  // namespace lfd

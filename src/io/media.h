#pragma once
// OpenCV helpers shared by image.cc and video.cc (private to src/io).

#include <opencv2/core.hpp>
#include <string>

#include "roadschool/render/image.h"

namespace roadschool::io {

cv::Mat ToBgr(const render::Image& image);
render::Image FromBgr(const cv::Mat& bgr);
/// A temporary file next to `path` with the same extension (OpenCV picks the format by it).
std::string TempPath(const std::string& path);
void DrawLabel(cv::Mat& img, const std::string& text, cv::Point at, double scale, cv::Scalar colour);
/// `text` cut (ending in "..") to at most `max_width` pixels as DrawLabel draws it at `scale`.
std::string FitText(const std::string& text, double scale, int max_width);

}  // namespace roadschool::io

// Image files and composition, with OpenCV.

#include "roadschool/io/image.h"

#include <unistd.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "media.h"
#include "roadschool/core/types.h"

namespace roadschool::io {
namespace fs = std::filesystem;

cv::Mat ToBgr(const render::Image& image) {
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

render::Image FromBgr(const cv::Mat& bgr) {
  render::Image out;
  out.Resize(bgr.cols, bgr.rows);
  cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, out.rgb.data());
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return out;
}

std::string TempPath(const std::string& path) {
  const fs::path p(path);
  return (p.parent_path() /
          ("." + p.stem().string() + ".tmp" + std::to_string(getpid()) + p.extension().string()))
      .string();
}

void WritePng(const std::string& path, const render::Image& image) {
  if (fs::path(path).extension() != ".png") throw InputError(path + ": an image file must end in .png");
  const std::string temp = TempPath(path);
  bool ok = false;
  try {
    ok = cv::imwrite(temp, ToBgr(image));
  } catch (const cv::Exception&) {
    ok = false;
  }
  std::error_code ec;
  if (ok) fs::rename(temp, path, ec);
  if (!ok || ec) {
    fs::remove(temp, ec);
    throw InputError(path + ": cannot write the image (does its folder exist and is it writable?)");
  }
}

render::Image ReadImage(const std::string& path) {
  const cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
  if (bgr.empty()) throw InputError(path + ": cannot read the image (missing or not an image file)");
  return FromBgr(bgr);
}

render::Image Scale(const render::Image& image, double factor) {
  const cv::Mat src(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.rgb.data()));
  render::Image out;
  out.Resize(std::max(1, static_cast<int>(std::lround(image.width * factor))),
             std::max(1, static_cast<int>(std::lround(image.height * factor))));
  cv::Mat dst(out.height, out.width, CV_8UC3, out.rgb.data());
  cv::resize(src, dst, dst.size(), 0, 0, factor >= 1.0 ? cv::INTER_NEAREST : cv::INTER_AREA);
  return out;
}

void DrawLabel(cv::Mat& img, const std::string& text, cv::Point at, double scale, cv::Scalar colour) {
  // dark outline under the text so it reads on any background
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

render::Image Mosaic(const std::vector<render::Image>& images, const std::vector<std::string>& labels,
                     int columns) {
  if (images.empty()) return {};
  columns = std::max(1, columns);
  const int w = images[0].width, h = images[0].height;
  const int rows = (static_cast<int>(images.size()) + columns - 1) / columns;
  render::Image out;
  out.Resize(w * columns, h * rows);
  cv::Mat canvas(out.height, out.width, CV_8UC3, out.rgb.data());
  canvas.setTo(cv::Scalar(0, 0, 0));
  for (size_t i = 0; i < images.size(); ++i) {
    const render::Image& im = images[i];
    const cv::Mat src(im.height, im.width, CV_8UC3, const_cast<uint8_t*>(im.rgb.data()));
    cv::Mat cell =
        canvas(cv::Rect(static_cast<int>(i % columns) * w, static_cast<int>(i / columns) * h, w, h));
    if (im.width == w && im.height == h) {
      src.copyTo(cell);
    } else {
      cv::resize(src, cell, cell.size(), 0, 0, cv::INTER_AREA);
    }
    // canvas holds RGB: the label colour is given as RGB too
    if (i < labels.size()) DrawLabel(cell, labels[i], {6, 18}, 0.5, cv::Scalar(255, 255, 255));
  }
  return out;
}

}  // namespace roadschool::io

#include <fstream>

namespace roadschool::io {

render::Image SideBySide(const std::vector<render::Image>& images, int height) {
  int width = 0;
  std::vector<int> widths;
  for (const auto& im : images) {
    widths.push_back(
        std::max(1, static_cast<int>(std::lround(static_cast<double>(im.width) * height / im.height))));
    width += widths.back();
  }
  render::Image out;
  out.Resize(width, height);
  cv::Mat canvas(out.height, out.width, CV_8UC3, out.rgb.data());
  int x = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    const render::Image& im = images[i];
    const cv::Mat src(im.height, im.width, CV_8UC3, const_cast<uint8_t*>(im.rgb.data()));
    cv::Mat cell = canvas(cv::Rect(x, 0, widths[i], height));
    cv::resize(src, cell, cell.size(), 0, 0, height >= im.height ? cv::INTER_NEAREST : cv::INTER_AREA);
    x += widths[i];
  }
  return out;
}

void WriteNpy(const std::string& path, const std::vector<uint8_t>& data, const std::vector<int>& shape) {
  std::string dims;
  for (int d : shape) dims += std::to_string(d) + ", ";
  if (shape.size() > 1) dims.resize(dims.size() - 2);
  std::string header = "{'descr': '|u1', 'fortran_order': False, 'shape': (" + dims + "), }";
  // magic (6) + version (2) + length (2) + header, padded with spaces to a multiple of 64, newline-terminated
  while ((10 + header.size() + 1) % 64) header += ' ';
  header += '\n';
  const std::string temp = TempPath(path);
  {
    std::ofstream f(temp, std::ios::binary);
    const uint16_t len = static_cast<uint16_t>(header.size());
    f.write("\x93NUMPY\x01\x00", 8);
    f.put(static_cast<char>(len & 0xff));
    f.put(static_cast<char>(len >> 8));
    f.write(header.data(), static_cast<std::streamsize>(header.size()));
    f.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
    if (!f) {
      std::error_code ec;
      fs::remove(temp, ec);
      throw InputError(path + ": cannot write (does its folder exist and is it writable?)");
    }
  }
  std::error_code ec;
  fs::rename(temp, path, ec);
  if (ec) throw InputError(path + ": cannot move the file into place");
}

}  // namespace roadschool::io

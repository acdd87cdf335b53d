// Image files and composition, with OpenCV.

#include "roadschool/io/image.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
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

std::string FitText(const std::string& text, double scale, int max_width) {
  const auto width = [&](const std::string& t) {
    int baseline = 0;
    return cv::getTextSize(t, cv::FONT_HERSHEY_SIMPLEX, scale, 3, &baseline).width;
  };
  if (width(text) <= max_width) return text;
  std::string cut = text;
  while (!cut.empty() && width(cut + "..") > max_width) cut.pop_back();
  return cut + "..";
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

namespace roadschool::io {

void WriteLineChart(const std::string& path, const std::string& title, const std::string& x_label,
                    const std::vector<Series>& series) {
  const int W = 800, H = 480, left = 70, right = 20, top = 40, bottom = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const Series& s : series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i]) || !std::isfinite(s.x[i])) continue;
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
    }
  }
  if (x0 > x1) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (x1 - x0 < 1e-9) x1 = x0 + 1;
  y0 = std::min(y0, 0.0);
  if (y1 - y0 < 1e-9) y1 = y0 + 1;
  y1 += 0.05 * (y1 - y0);
  const auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * (W - left - right); };
  const auto py = [&](double y) { return H - bottom - (y - y0) / (y1 - y0) * (H - top - bottom); };
  const cv::Scalar grid(225, 225, 225), ink(40, 40, 40);
  // grid lines at round values: about five a side, 1, 2 or 5 times a power of ten apart
  const auto step = [](double range) {
    const double raw = range / 5, p = std::pow(10.0, std::floor(std::log10(raw))), f = raw / p;
    return p * (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10);
  };
  const double sx = step(x1 - x0), sy = step(y1 - y0);
  char buf[32];
  for (double y = std::ceil(y0 / sy - 1e-9) * sy; y <= y1 + 1e-9 * sy; y += sy) {
    cv::line(img, {left, static_cast<int>(py(y))}, {W - right, static_cast<int>(py(y))}, grid, 1);
    std::snprintf(buf, sizeof buf, "%.3g", std::abs(y) < 1e-9 * sy ? 0.0 : y);
    cv::putText(img, buf, {5, static_cast<int>(py(y)) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
  }
  for (double x = std::ceil(x0 / sx - 1e-9) * sx; x <= x1 + 1e-9 * sx; x += sx) {
    cv::line(img, {static_cast<int>(px(x)), top}, {static_cast<int>(px(x)), H - bottom}, grid, 1);
    std::snprintf(buf, sizeof buf, "%.3g", std::abs(x) < 1e-9 * sx ? 0.0 : x);
    cv::putText(img, buf, {static_cast<int>(px(x)) - 10, H - bottom + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1,
                cv::LINE_AA);
  }
  cv::rectangle(img, {left, top}, {W - right, H - bottom}, ink, 1);
  cv::putText(img, title, {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, ink, 1, cv::LINE_AA);
  cv::putText(img, x_label, {W / 2 - 20, H - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
  const cv::Scalar colours[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214}, {189, 103, 148}};
  for (size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    const cv::Scalar c = colours[k % 5];
    std::vector<cv::Point> pts;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (std::isfinite(s.y[i])) pts.emplace_back(static_cast<int>(px(s.x[i])), static_cast<int>(py(s.y[i])));
    }
    if (pts.size() > 1) cv::polylines(img, pts, false, c, 2, cv::LINE_AA);
    for (const cv::Point& p : pts) cv::circle(img, p, 3, c, cv::FILLED, cv::LINE_AA);
    const int ly = top + 20 + 20 * static_cast<int>(k);
    cv::line(img, {W - right - 170, ly - 4}, {W - right - 145, ly - 4}, c, 2);
    cv::putText(img, s.name, {W - right - 140, ly}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  }
  render::Image out;
  out.Resize(W, H);
  cv::Mat rgb(H, W, CV_8UC3, out.rgb.data());
  cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
  WritePng(path, out);
}

}  // namespace roadschool::io

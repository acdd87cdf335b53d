#pragma once
// Image files and picture composition (OpenCV stays inside src/io).

#include <string>
#include <vector>

#include "roadschool/render/image.h"

namespace roadschool::io {

/// Writes a PNG (to a temporary file, then renamed). Throws InputError naming
/// the path when it cannot be written.
void WritePng(const std::string& path, const render::Image& image);
/// Reads a PNG or any image OpenCV reads, as RGB. Throws InputError if it cannot.
render::Image ReadImage(const std::string& path);

/// Scales an image by an integer or fractional factor (nearest neighbour for
/// factors >= 1 keeps BEV pixels crisp; area averaging below 1).
render::Image Scale(const render::Image& image, double factor);
/// Tiles images (all scaled to the first one's size) in rows of `columns`,
/// each with its label written in its top-left corner.
render::Image Mosaic(const std::vector<render::Image>& images, const std::vector<std::string>& labels,
                     int columns);

}  // namespace roadschool::io

namespace roadschool::io {

/// Places images left to right, each scaled to `height` px (nearest neighbour
/// when enlarging), on one row.
render::Image SideBySide(const std::vector<render::Image>& images, int height);
/// Writes a uint8 array as a NumPy .npy file (temporary file, then renamed);
/// `shape` e.g. {C, H, W}. Readable with numpy.load and no roadschool code.
void WriteNpy(const std::string& path, const std::vector<uint8_t>& data, const std::vector<int>& shape);

}  // namespace roadschool::io

namespace roadschool::io {

/// One line of a chart.
struct Series {
  std::string name;
  std::vector<double> x, y;  // same length; NaN values are skipped
};
/// Writes a line chart PNG (axes from the data, a legend): loss curves.
void WriteLineChart(const std::string& path, const std::string& title, const std::string& x_label,
                    const std::vector<Series>& series);

}  // namespace roadschool::io

#pragma once
// A plain RGB picture, as the renderer produces it and io/ writes it.

#include <cstdint>
#include <vector>

namespace roadschool::render {

/// An 8-bit RGB image, row-major, top row first: pixel (row, col) channel k is
/// rgb[(row * width + col) * 3 + k].
struct Image {
  int width = 0;             // [px]
  int height = 0;            // [px]
  std::vector<uint8_t> rgb;  // [H, W, 3]

  void Resize(int w, int h) {
    width = w;
    height = h;
    rgb.resize(static_cast<size_t>(w) * h * 3);
  }
  const uint8_t* At(int row, int col) const {
    return rgb.data() + (static_cast<size_t>(row) * width + col) * 3;
  }
  uint8_t* At(int row, int col) { return rgb.data() + (static_cast<size_t>(row) * width + col) * 3; }
};

}  // namespace roadschool::render

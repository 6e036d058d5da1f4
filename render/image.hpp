// RGB images, PNG files and the pixel comparison used by the visual
// regression tests and scripts/regen-goldens.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace loopsim::render {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // top row first, 3 bytes per pixel
};

// PNG, 8-bit RGB, no row filter and libdeflate's level 2 (render/image.cpp):
// about 8 ms of one core for a 1280x720 frame here (zlib level 1 with the
// "sub" filter: 13-14 ms).
std::vector<std::uint8_t> encode_png(const std::uint8_t* rgb_top_down, int width, int height);
// The same from PNG scanlines: `height` rows of a filter byte (0: none) and
// 3 * width bytes (frame.hpp), compressed as they are, with no copy.
std::vector<std::uint8_t> encode_png_scanlines(const std::uint8_t* rows, int width, int height);
// Writes `path` atomically: PATH.tmp first, then renamed. Throws std::runtime_error.
void write_png(const std::string& path, const Image& image);
void write_file_atomic(const std::string& path, const std::vector<std::uint8_t>& bytes);
Image read_png(const std::string& path);  // throws std::runtime_error

// Pixel comparison: a pixel differs when one of its channels differs by more
// than `threshold` (0-255).
struct ImageDiff {
  bool same_size = false;
  long differing = 0;
  double fraction = 0.0;  // differing / all pixels
  int max_delta = 0;      // largest channel difference anywhere
  Image diff;             // differing pixels in red over a faded copy of `expected`
};
ImageDiff compare_images(const Image& expected, const Image& actual, int threshold);

}  // namespace loopsim::render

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

// How PNGs are compressed (render/output/image.cpp), both without a row filter:
// - Small: libdeflate level 2, about 7 ms of one core for a 1280x720 frame
//   here (zlib level 1 with the "sub" filter: 13-14 ms);
// - Fast: an encoder for rendered frames (fast_deflate.hpp: matches at one
//   pixel and one row back only), about 3 ms, files ~1.5x as large.
enum class PngCompression { Fast, Small };
// PNG, 8-bit RGB, Small (the goldens, screenshots).
std::vector<std::uint8_t> encode_png(const std::uint8_t* rgb_top_down, int width, int height);
// The same from PNG scanlines: `height` rows of a filter byte (0: none) and
// 3 * width bytes (frame.hpp), compressed as they are, with no copy.
std::vector<std::uint8_t> encode_png_scanlines(const std::uint8_t* rows, int width, int height,
                                               PngCompression how = PngCompression::Fast);
// Writes `path` atomically (sim/io/output_file.hpp: a temporary of this process,
// renamed only over a regular file or nothing). Throws InputError or WriteError.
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

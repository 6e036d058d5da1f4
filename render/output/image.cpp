#include "render/output/image.hpp"

#include <libdeflate.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include <stb_image.h>

#include "render/output/fast_deflate.hpp"
#include "sim/io/output_file.hpp"

// PNG's deflate through libdeflate (stb_image_write's own costs ~50 ms per
// 720p frame, zlib's at level 1 ~11 ms), one compressor per thread (the
// writer threads encode at the same time). libdeflate's output depends only
// on the input and the level, so the PNG bytes stay the same from run to run.
static constexpr int kDeflateLevel = 2;

namespace loopsim::render {

namespace {
// A chunk whose `n` data bytes are already at p + 8: length, type, CRC.
size_t finish_chunk(std::uint8_t* p, const char type[4], size_t n) {
  put_u32(p, static_cast<std::uint32_t>(n));
  std::memcpy(p + 4, type, 4);
  put_u32(p + 8 + n, static_cast<std::uint32_t>(libdeflate_crc32(0, p + 4, n + 4)));
  return n + 12;
}
}  // namespace

// The same bytes as stb_image_write with libdeflate under it wrote before
// (signature, IHDR, one IDAT, IEND), written here because stb copies every
// row into a buffer of its own first and computes the CRC a byte at a time
// (~1 ms per 720p frame together); libdeflate's CRC is vectorised.
std::vector<std::uint8_t> encode_png_scanlines(const std::uint8_t* rows, int w, int h, PngCompression how) {
  struct Compressor {
    libdeflate_compressor* c = libdeflate_alloc_compressor(kDeflateLevel);
    ~Compressor() { libdeflate_free_compressor(c); }
  };
  thread_local Compressor z;
  if (!z.c) throw std::runtime_error("PNG encoding failed (out of memory)");
  const size_t row = static_cast<size_t>(w) * 3 + 1;  // a scanline: filter byte + RGB
  const size_t in = row * static_cast<size_t>(h);
  const bool fast = how == PngCompression::Fast && row <= 32768;  // a deflate distance is at most 32 KiB
  const size_t bound = fast ? fastdeflate::bound(in) : libdeflate_zlib_compress_bound(z.c, in);
  static const std::uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  thread_local std::vector<std::uint8_t> scratch;  // the worst case, kept: the file is ~1/10 of it
  scratch.resize(std::max(scratch.size(), 8 + 25 + 12 + bound + 12));
  std::uint8_t* p = scratch.data();
  std::memcpy(p, kSignature, 8);
  p += 8;
  put_u32(p + 8, static_cast<std::uint32_t>(w));
  put_u32(p + 12, static_cast<std::uint32_t>(h));
  const std::uint8_t ihdr[5] = {8, 2, 0, 0, 0};  // 8 bits, RGB, deflate, adaptive filtering, no interlace
  std::memcpy(p + 16, ihdr, 5);
  p += finish_chunk(p, "IHDR", 13);
  const size_t n = fast ? fastdeflate::compress(rows, in, row, p + 8) : libdeflate_zlib_compress(z.c, rows, in, p + 8, bound);
  if (n == 0) throw std::runtime_error("PNG encoding failed (compression)");
  p += finish_chunk(p, "IDAT", n);
  p += finish_chunk(p, "IEND", 0);
  return std::vector<std::uint8_t>(scratch.data(), p);
}

std::vector<std::uint8_t> encode_png(const std::uint8_t* rgb, int w, int h) {
  // no row filter ("none"): with libdeflate, the frames' flat areas compress
  // as long matches of raw rows; measured on 960x540 frames, "none" gives
  // 4-10% smaller files than "sub" in 65% of its time (stb's five-way trial
  // costs more still)
  const size_t row = static_cast<size_t>(w) * 3;
  std::vector<std::uint8_t> rows((row + 1) * static_cast<size_t>(h));
  for (int y = 0; y < h; ++y) {
    rows[y * (row + 1)] = 0;
    std::memcpy(&rows[y * (row + 1) + 1], rgb + y * row, row);
  }
  return encode_png_scanlines(rows.data(), w, h, PngCompression::Small);
}

void write_file_atomic(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  loopsim::write_file_atomic(path, bytes.data(), bytes.size());
}

void write_png(const std::string& path, const Image& im) {
  write_file_atomic(path, encode_png(im.rgb.data(), im.width, im.height));
}

Image read_png(const std::string& path) {
  int w = 0, h = 0, n = 0;
  unsigned char* p = stbi_load(path.c_str(), &w, &h, &n, 3);
  if (!p) throw std::runtime_error(path + ": cannot read PNG: " + stbi_failure_reason());
  Image im;
  im.width = w;
  im.height = h;
  im.rgb.assign(p, p + static_cast<size_t>(w) * h * 3);
  stbi_image_free(p);
  return im;
}

ImageDiff compare_images(const Image& e, const Image& a, int threshold) {
  ImageDiff d;
  d.same_size = e.width == a.width && e.height == a.height;
  if (!d.same_size) {
    d.differing = static_cast<long>(std::max(e.width * e.height, a.width * a.height));
    d.fraction = 1.0;
    d.max_delta = 255;
    return d;
  }
  d.diff.width = e.width;
  d.diff.height = e.height;
  d.diff.rgb.resize(e.rgb.size());
  const size_t n = static_cast<size_t>(e.width) * e.height;
  for (size_t i = 0; i < n; ++i) {
    int delta = 0;
    for (int c = 0; c < 3; ++c) delta = std::max(delta, std::abs(int(e.rgb[3 * i + c]) - int(a.rgb[3 * i + c])));
    d.max_delta = std::max(d.max_delta, delta);
    std::uint8_t* out = &d.diff.rgb[3 * i];
    if (delta > threshold) {
      ++d.differing;
      out[0] = 255;
      out[1] = out[2] = 0;
    } else {
      const std::uint8_t grey =
          static_cast<std::uint8_t>(191 + (int(e.rgb[3 * i]) + e.rgb[3 * i + 1] + e.rgb[3 * i + 2]) / 12);
      out[0] = out[1] = out[2] = grey;
    }
  }
  d.fraction = static_cast<double>(d.differing) / static_cast<double>(n);
  return d;
}

}  // namespace loopsim::render

#include "render/image.hpp"

#include <libdeflate.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include <stb_image.h>

// stb's own deflate costs ~50 ms per 720p frame, zlib's at level 1 ~11 ms:
// route it to libdeflate, one compressor per thread (the writer threads encode
// at the same time). libdeflate's output depends only on the input and the
// level, so the PNG bytes stay the same from run to run.
static constexpr int kDeflateLevel = 2;
static unsigned char* loopsim_zlib_compress(unsigned char* data, int data_len, int* out_len, int /*quality*/) {
  struct Compressor {
    libdeflate_compressor* c = libdeflate_alloc_compressor(kDeflateLevel);
    ~Compressor() { libdeflate_free_compressor(c); }
  };
  thread_local Compressor z;
  if (!z.c) return nullptr;
  const size_t bound = libdeflate_zlib_compress_bound(z.c, static_cast<size_t>(data_len));
  auto* out = static_cast<unsigned char*>(std::malloc(bound));
  if (!out) return nullptr;
  const size_t n = libdeflate_zlib_compress(z.c, data, static_cast<size_t>(data_len), out, bound);
  if (n == 0) {
    std::free(out);
    return nullptr;
  }
  *out_len = static_cast<int>(n);
  return out;
}
#define STBIW_ZLIB_COMPRESS loopsim_zlib_compress
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
#include <stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace loopsim::render {

std::vector<std::uint8_t> encode_png(const std::uint8_t* rgb, int w, int h) {
  // no row filter ("none"): with libdeflate, the frames' flat areas compress
  // as long matches of raw rows; measured on 960x540 frames, "none" gives
  // 4-10% smaller files than "sub" in 65% of its time (stb's five-way trial
  // costs more still)
  static const int filter = (stbi_write_force_png_filter = 0);
  (void)filter;
  int len = 0;
  unsigned char* png = stbi_write_png_to_mem(rgb, w * 3, w, h, 3, &len);
  if (!png) throw std::runtime_error("PNG encoding failed (out of memory)");
  std::vector<std::uint8_t> out(png, png + len);
  STBIW_FREE(png);
  return out;
}

void write_file_atomic(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(tmp + ": cannot write: " + std::strerror(errno));
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const int err = errno;
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error(tmp + ": write failed: " + std::strerror(ok ? errno : err));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot rename into place: " + std::strerror(errno));
  }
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

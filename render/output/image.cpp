#include "render/output/image.hpp"

#include <libdeflate.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include <stb_image.h>

#include "sim/io/output_file.hpp"

// PNG's deflate through libdeflate (stb_image_write's own costs ~50 ms per
// 720p frame, zlib's at level 1 ~11 ms), one compressor per thread (the
// writer threads encode at the same time). libdeflate's output depends only
// on the input and the level, so the PNG bytes stay the same from run to run.
static constexpr int kDeflateLevel = 2;

namespace loopsim::render {

namespace {
void put_u32(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}
// A chunk whose `n` data bytes are already at p + 8: length, type, CRC.
size_t finish_chunk(std::uint8_t* p, const char type[4], size_t n) {
  put_u32(p, static_cast<std::uint32_t>(n));
  std::memcpy(p + 4, type, 4);
  put_u32(p + 8 + n, static_cast<std::uint32_t>(libdeflate_crc32(0, p + 4, n + 4)));
  return n + 12;
}
// [SECTION] a deflate encoder for rendered frames --------------------------------
//
// libdeflate at its fastest levels compresses ~400 MB/s here: 7 ms of a 720p
// frame's 2.8 MB of scanlines, the largest single cost of a frame. Rendered
// frames repeat in two ways that a general matcher searches for at length:
// a pixel equal to its left neighbour (flat fills, rows of the sky gradient,
// the panels) and a run equal to the row above. This encoder looks at exactly
// those two distances (3 bytes and one scanline), greedily, and codes the
// tokens with a dynamic Huffman block per MiB of input: 3.2 ms instead of 6.9 ms for a 720p
// frame, for files ~1.5x as large (486 against 311 kB; other distances or a
// PNG row filter gained under 5%). Deterministic: the output depends only on
// the input.
namespace fastdeflate {

struct BitWriter {
  std::uint8_t* out;
  std::uint64_t buf = 0;
  int count = 0;
  void put(std::uint32_t bits, int n) {  // n <= 32
    buf |= static_cast<std::uint64_t>(bits) << count;
    count += n;
    if (count >= 32) {
      const std::uint32_t w = static_cast<std::uint32_t>(buf);
      std::memcpy(out, &w, 4);  // little-endian: deflate's bit order
      out += 4;
      buf >>= 32;
      count -= 32;
    }
  }
  void flush() {
    while (count > 0) {
      *out++ = static_cast<std::uint8_t>(buf);
      buf >>= 8;
      count -= 8;
    }
    count = 0;
    buf = 0;
  }
};

// Code lengths (at most max_len bits) for freq[0..n), canonical codes bit-reversed for LSB-first output.
void huffman(const std::uint32_t* freq, int n, int max_len, std::uint8_t* len, std::uint16_t* code) {
  std::vector<int> sym;
  for (int i = 0; i < n; ++i) {
    len[i] = 0;
    if (freq[i]) sym.push_back(i);
  }
  if (sym.empty()) return;
  if (sym.size() == 1) {  // one symbol: a one-bit code (a second, unused one keeps the code complete)
    len[sym[0]] = 1;
    len[sym[0] == 0 ? 1 : 0] = 1;
  } else {
    std::stable_sort(sym.begin(), sym.end(), [&](int a, int b) { return freq[a] < freq[b]; });
    const int m = static_cast<int>(sym.size());
    // two-queue Huffman: leaves 0..m-1 (sorted), internal nodes m.. in order of creation
    std::vector<std::uint64_t> w(2 * m);
    std::vector<int> parent(2 * m, -1);
    for (int i = 0; i < m; ++i) w[i] = freq[sym[i]];
    int leaf = 0, node = m, next = m;
    auto take = [&]() {
      if (leaf < m && (node >= next || w[leaf] <= w[node])) return leaf++;
      return node++;
    };
    while (next < 2 * m - 1) {
      const int a = take(), b = take();
      w[next] = w[a] + w[b];
      parent[a] = parent[b] = next;
      ++next;
    }
    std::vector<int> depth(2 * m, 0);
    for (int i = 2 * m - 3; i >= 0; --i) depth[i] = depth[parent[i]] + 1;
    int count[33] = {};
    for (int i = 0; i < m; ++i) ++count[std::min(depth[i], 32)];
    // limit the lengths (as miniz does): fold longer codes into max_len, then
    // lengthen shorter ones until the code is complete again
    for (int i = max_len + 1; i <= 32; ++i) {
      count[max_len] += count[i];
      count[i] = 0;
    }
    std::uint32_t total = 0;
    for (int i = max_len; i > 0; --i) total += static_cast<std::uint32_t>(count[i]) << (max_len - i);
    while (total != (1u << max_len)) {
      --count[max_len];
      for (int i = max_len - 1; i > 0; --i)
        if (count[i]) {
          --count[i];
          count[i + 1] += 2;
          break;
        }
      --total;
    }
    // the rarest symbols get the longest codes
    int k = 0;
    for (int l = max_len; l > 0; --l)
      for (int c = count[l]; c > 0; --c) len[sym[k++]] = static_cast<std::uint8_t>(l);
  }
  int bl[16] = {}, next_code[16] = {};
  for (int i = 0; i < n; ++i) ++bl[len[i]];
  bl[0] = 0;
  for (int l = 1, c = 0; l <= 15; ++l) {
    c = (c + bl[l - 1]) << 1;
    next_code[l] = c;
  }
  for (int i = 0; i < n; ++i) {
    if (!len[i]) continue;
    std::uint32_t c = static_cast<std::uint32_t>(next_code[len[i]]++), r = 0;
    for (int b = 0; b < len[i]; ++b, c >>= 1) r = (r << 1) | (c & 1);
    code[i] = static_cast<std::uint16_t>(r);
  }
}

// deflate's length and distance codes
struct Codes {
  std::uint16_t len_sym[259];
  std::uint8_t len_bits[259];
  std::uint16_t len_extra[259];
  Codes() {
    static const int base[29] = {3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31,
                                 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
    static const int extra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
    for (int l = 3; l <= 258; ++l) {
      int c = 28;
      while (base[c] > l) --c;
      len_sym[l] = static_cast<std::uint16_t>(257 + c);
      len_bits[l] = static_cast<std::uint8_t>(extra[c]);
      len_extra[l] = static_cast<std::uint16_t>(l - base[c]);
    }
  }
};
void dist_code(int d, int& sym, int& bits, int& extra) {
  static const int base[30] = {1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193,
                               257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
  int c = 29;
  while (base[c] > d) --c;
  sym = c;
  bits = c < 4 ? 0 : c / 2 - 1;
  extra = d - base[c];
}

inline size_t match_length(const std::uint8_t* a, const std::uint8_t* b, size_t max) {
  size_t n = 0;
  while (n + 8 <= max) {
    std::uint64_t x, y;
    std::memcpy(&x, a + n, 8);
    std::memcpy(&y, b + n, 8);
    if (x != y) return n + static_cast<size_t>(__builtin_ctzll(x ^ y) >> 3);
    n += 8;
  }
  while (n < max && a[n] == b[n]) ++n;
  return n;
}

constexpr size_t kBlock = size_t{1} << 20;  // input bytes per block (each with its own codes)
size_t bound(size_t n) { return 2 * n + 1024 + (n / kBlock + 1) * 320; }

// A zlib stream of p[0..n) with matches at distance 3 and `row` only (row <= 32768).
// `out` must hold bound(n) bytes. Returns the stream's size.
size_t compress(const std::uint8_t* p, size_t n, size_t row, std::uint8_t* out) {
  static const Codes codes;
  constexpr int kMinMatch = 4;
  std::uint8_t* o = out;
  *o++ = 0x78;  // zlib: deflate, 32 KiB window
  *o++ = 0x01;  // fastest, no dictionary; (0x78 * 256 + 0x01) % 31 == 0
  BitWriter bw{o};
  thread_local std::vector<std::uint32_t> tok;
  tok.resize(kBlock + 1);
  size_t i = 0;
  do {  // blocks of kBlock input bytes
    // 1. tokens: a literal byte, or bit 31 | length << 16 | 1 for distance `row`, 0 for 3
    const size_t end = std::min(n, i + kBlock);
    std::uint32_t lit_freq[286] = {}, dist_freq[30] = {};
    size_t nt = 0;
    std::uint32_t far_count = 0, near_count = 0;
    while (i < end) {
      const size_t max = std::min<size_t>(258, n - i);
      const size_t l3 = i >= 3 ? match_length(p + i, p + i - 3, max) : 0;
      const size_t lr = i >= row ? match_length(p + i, p + i - row, max) : 0;
      const size_t l = std::max(l3, lr);
      if (l >= kMinMatch) {
        const bool far = lr >= l3;
        tok[nt++] = 0x80000000u | static_cast<std::uint32_t>(l) << 16 | (far ? 1u : 0u);
        ++lit_freq[codes.len_sym[l]];
        (far ? far_count : near_count)++;
        i += l;
      } else {
        tok[nt++] = p[i];
        ++lit_freq[p[i]];
        ++i;
      }
    }
    lit_freq[256] = 1;  // end of block
    int near_sym, near_bits, near_extra, far_sym, far_bits, far_extra;
    dist_code(3, near_sym, near_bits, near_extra);
    dist_code(static_cast<int>(row), far_sym, far_bits, far_extra);
    dist_freq[near_sym] += near_count;
    dist_freq[far_sym] += far_count;
    if (!near_count && !far_count) dist_freq[0] = 1;  // a distance code must exist
    std::uint8_t lit_len[286], dist_len[30];
    std::uint16_t lit_code[286], dist_code_[30];
    huffman(lit_freq, 286, 15, lit_len, lit_code);
    huffman(dist_freq, 30, 15, dist_len, dist_code_);

    // 2. the block header: the code lengths, run-length coded
    int nlit = 286, ndist = 30;
    while (nlit > 257 && !lit_len[nlit - 1]) --nlit;
    while (ndist > 1 && !dist_len[ndist - 1]) --ndist;
    std::uint8_t lens[316];
    std::memcpy(lens, lit_len, nlit);
    std::memcpy(lens + nlit, dist_len, ndist);
    const int nlens = nlit + ndist;
    std::vector<std::uint16_t> rle;  // symbol | extra << 8
    std::uint32_t cl_freq[19] = {};
    for (int k = 0; k < nlens;) {
      int run = 1;
      while (k + run < nlens && lens[k + run] == lens[k]) ++run;
      if (lens[k] == 0 && run >= 3) {
        const int r = std::min(run, 138);
        if (r >= 11) rle.push_back(static_cast<std::uint16_t>(18 | (r - 11) << 8)), ++cl_freq[18];
        else rle.push_back(static_cast<std::uint16_t>(17 | (r - 3) << 8)), ++cl_freq[17];
        k += r;
      } else if (lens[k] != 0 && run >= 4) {
        rle.push_back(lens[k]), ++cl_freq[lens[k]];
        const int r = std::min(run - 1, 6);
        rle.push_back(static_cast<std::uint16_t>(16 | (r - 3) << 8)), ++cl_freq[16];
        k += 1 + r;
      } else {
        rle.push_back(lens[k]), ++cl_freq[lens[k]];
        ++k;
      }
    }
    std::uint8_t cl_len[19];
    std::uint16_t cl_code[19];
    huffman(cl_freq, 19, 7, cl_len, cl_code);
    static const int kOrder[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
    int ncl = 19;
    while (ncl > 4 && !cl_len[kOrder[ncl - 1]]) --ncl;

    bw.put(i >= n ? 1 : 0, 1);  // the final block?
    bw.put(2, 2);  // dynamic Huffman codes
    bw.put(static_cast<std::uint32_t>(nlit - 257), 5);
    bw.put(static_cast<std::uint32_t>(ndist - 1), 5);
    bw.put(static_cast<std::uint32_t>(ncl - 4), 4);
    for (int k = 0; k < ncl; ++k) bw.put(cl_len[kOrder[k]], 3);
    static const int kClExtra[3] = {2, 3, 7};
    for (std::uint16_t r : rle) {
      const int s = r & 0xff;
      bw.put(cl_code[s], cl_len[s]);
      if (s >= 16) bw.put(static_cast<std::uint32_t>(r >> 8), kClExtra[s - 16]);
    }

    // 3. the tokens
    const std::uint32_t near_d = dist_code_[near_sym], far_d = dist_code_[far_sym];
    const int near_dl = dist_len[near_sym], far_dl = dist_len[far_sym];
    for (size_t k = 0; k < nt; ++k) {
      const std::uint32_t t = tok[k];
      if (!(t & 0x80000000u)) {
        bw.put(lit_code[t], lit_len[t]);
        continue;
      }
      const int l = static_cast<int>((t >> 16) & 0x1ff), s = codes.len_sym[l];
      bw.put(lit_code[s], lit_len[s]);
      if (codes.len_bits[l]) bw.put(codes.len_extra[l], codes.len_bits[l]);
      if (t & 1) {
        bw.put(far_d, far_dl);
        if (far_bits) bw.put(static_cast<std::uint32_t>(far_extra), far_bits);
      } else {
        bw.put(near_d, near_dl);
      }
    }
    bw.put(lit_code[256], lit_len[256]);
  } while (i < n);
  bw.flush();
  o = bw.out;
  const std::uint32_t adler = libdeflate_adler32(1, p, n);
  put_u32(o, adler);
  return static_cast<size_t>(o + 4 - out);
}

}  // namespace fastdeflate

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

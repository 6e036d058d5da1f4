// The fast deflate encoder (fast_deflate.hpp): per block of input, greedy
// tokens at the two distances, Huffman codes limited to 15 bits, the block
// header with its run-length coded code lengths, then the tokens.
#include "render/output/fast_deflate.hpp"

#include <libdeflate.h>

#include <algorithm>
#include <cstring>
#include <vector>

namespace loopsim::render::fastdeflate {
namespace {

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
constexpr int kMinMatch = 4;

const Codes& deflate_codes() {
  static const Codes codes;
  return codes;
}

// One block's tokens (in the caller's buffer) and the counts of their symbols.
struct Block {
  size_t nt = 0;  // tokens
  std::uint32_t lit_freq[286] = {}, dist_freq[30] = {};
  std::uint32_t far_count = 0, near_count = 0;
};

// A block's Huffman codes.
struct BlockCodes {
  std::uint8_t lit_len[286], dist_len[30];
  std::uint16_t lit_code[286], dist_code[30];
};

// 1. The tokens of p[i..) to the end of its block: a literal byte, or bit 31 |
// length << 16 | 1 for distance `row`, 0 for 3. Returns where they end.
size_t tokenize(const std::uint8_t* p, size_t n, size_t row, size_t i, const Codes& codes, std::uint32_t* tok,
                Block& blk) {
  const size_t end = std::min(n, i + kBlock);
  size_t& nt = blk.nt;
  std::uint32_t* lit_freq = blk.lit_freq;
  std::uint32_t &far_count = blk.far_count, &near_count = blk.near_count;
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
  return i;
}

// 2. The block header: the code lengths, run-length coded.
void write_header(BitWriter& bw, bool final, const BlockCodes& bc) {
  const std::uint8_t* lit_len = bc.lit_len;
  const std::uint8_t* dist_len = bc.dist_len;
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

  bw.put(final ? 1 : 0, 1);  // the final block?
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
}

// 3. The tokens; the distance codes of 3 (near) and of the row (far).
void write_tokens(BitWriter& out, const std::uint32_t* tok, size_t nt, const Codes& codes, const BlockCodes& bc,
                  int near_sym, int far_sym, int far_bits, int far_extra) {
  BitWriter bw = out;  // a local copy: the stores through bw.out cannot change it
  const std::uint8_t* lit_len = bc.lit_len;
  const std::uint16_t* lit_code = bc.lit_code;
  const std::uint32_t near_d = bc.dist_code[near_sym], far_d = bc.dist_code[far_sym];
  const int near_dl = bc.dist_len[near_sym], far_dl = bc.dist_len[far_sym];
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
  out = bw;
}

}  // namespace

size_t bound(size_t n) { return 2 * n + 1024 + (n / kBlock + 1) * 320; }

size_t compress(const std::uint8_t* p, size_t n, size_t row, std::uint8_t* out) {
  const Codes& codes = deflate_codes();
  std::uint8_t* o = out;
  *o++ = 0x78;  // zlib: deflate, 32 KiB window
  *o++ = 0x01;  // fastest, no dictionary; (0x78 * 256 + 0x01) % 31 == 0
  BitWriter bw{o};
  thread_local std::vector<std::uint32_t> tok;
  tok.resize(kBlock + 1);
  size_t i = 0;
  do {  // blocks of kBlock input bytes
    Block blk;
    i = tokenize(p, n, row, i, codes, tok.data(), blk);
    blk.lit_freq[256] = 1;  // end of block
    int near_sym, near_bits, near_extra, far_sym, far_bits, far_extra;
    dist_code(3, near_sym, near_bits, near_extra);
    dist_code(static_cast<int>(row), far_sym, far_bits, far_extra);
    blk.dist_freq[near_sym] += blk.near_count;
    blk.dist_freq[far_sym] += blk.far_count;
    if (!blk.near_count && !blk.far_count) blk.dist_freq[0] = 1;  // a distance code must exist
    BlockCodes bc;
    huffman(blk.lit_freq, 286, 15, bc.lit_len, bc.lit_code);
    huffman(blk.dist_freq, 30, 15, bc.dist_len, bc.dist_code);
    write_header(bw, i >= n, bc);
    write_tokens(bw, tok.data(), blk.nt, codes, bc, near_sym, far_sym, far_bits, far_extra);
  } while (i < n);
  bw.flush();
  o = bw.out;
  const std::uint32_t adler = libdeflate_adler32(1, p, n);
  put_u32(o, adler);
  return static_cast<size_t>(o + 4 - out);
}

}  // namespace loopsim::render::fastdeflate

#include "render/output/postprocess.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace loopsim::render {
namespace {

// An edge: luma contrast at least 8/255 and at least 1/8 of the local maximum,
// next to a pixel flagged by its alpha.
constexpr int kEdgeMin = 8, kEdgeRelShift = 3, kFlagAlpha = 64;
constexpr float kReduceMul = 1.0f / 8.0f, kReduceMin = 1.0f / 128.0f, kSpanMax = 8.0f;

struct Src {
  const std::uint8_t* p;  // RGBA, bottom row first
  int w, h;
  const std::uint8_t* row(int y) const {  // y counted from the top, clamped
    return p + static_cast<size_t>(h - 1 - std::clamp(y, 0, h - 1)) * w * 4;
  }
  // RGB (0-255) at (x, y), bilinear between pixel centres, clamped to the image
  static int floor_int(float v) {  // std::floor is a library call on baseline x86-64
    const int i = static_cast<int>(v);
    return v < static_cast<float>(i) ? i - 1 : i;
  }
  void bilinear(float x, float y, float out[3]) const {
    const int ix = floor_int(x), iy = floor_int(y);
    const float fx = static_cast<float>(ix), fy = static_cast<float>(iy);
    const int x0 = std::clamp(ix, 0, w - 1) * 4, x1 = std::clamp(ix + 1, 0, w - 1) * 4;
    const std::uint8_t *r0 = row(iy), *r1 = row(iy + 1);
    const float ax = x - fx, ay = y - fy;
    const float w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay, w11 = ax * ay;
    for (int k = 0; k < 3; ++k) out[k] = w00 * r0[x0 + k] + w10 * r0[x1 + k] + w01 * r1[x0 + k] + w11 * r1[x1 + k];
  }
};

// RGBA -> RGB for one row (GCC vectorises this byte loop; packing words by
// hand was 2.4x slower)
inline void rgba_to_rgb(const std::uint8_t* __restrict s, std::uint8_t* __restrict d, int w) {
  for (int x = 0; x < w; ++x, s += 4, d += 3) {
    d[0] = s[0];
    d[1] = s[1];
    d[2] = s[2];
  }
}

inline float luma_of(const float c[3]) { return 0.299f * c[0] + 0.587f * c[1] + 0.114f * c[2]; }  // 0-255

// Inlined into each build of finish_frame (its loops are vectorised there).
#if defined(__GNUC__)
#define LOOPSIM_PASS_INLINE inline __attribute__((always_inline))
#else
#define LOOPSIM_PASS_INLINE inline
#endif

// The edge test of a row, branch-free on bytes (the compiler vectorises it):
// e[x] = 1 where the luma contrast around x (rows up, mid, down) is an edge
// next to a flagged pixel (cl: the flags of 3 rows, ORed per column).
LOOPSIM_PASS_INLINE void edge_row(const std::uint8_t* up, const std::uint8_t* mid, const std::uint8_t* down,
                                  const std::uint8_t* __restrict cl, std::uint8_t* __restrict e, int w) {
  for (int x = 0; x < w; ++x) {
    const std::uint8_t a = up[x - 1], b = up[x + 1], c = down[x - 1], d = down[x + 1], m = mid[x];
    const std::uint8_t lo = std::min(std::min(std::min(a, b), std::min(c, d)), m);
    const std::uint8_t hi = std::max(std::max(std::max(a, b), std::max(c, d)), m);
    const std::uint8_t threshold = std::max(static_cast<std::uint8_t>(kEdgeMin), static_cast<std::uint8_t>(hi >> kEdgeRelShift));
    const std::uint8_t near = cl[x] | cl[x + 1] | cl[x + 2];
    e[x] = static_cast<std::uint8_t>((near != 0) & (static_cast<std::uint8_t>(hi - lo) >= threshold));
  }
}

// FXAA's blend at pixel (x, y), whose luma rows are up, mid, down, into rgb (rows stride bytes apart).
LOOPSIM_PASS_INLINE void blend(const Src& src, const std::uint8_t* up, const std::uint8_t* mid,
                               const std::uint8_t* down, int x, int y, std::uint8_t* rgb, size_t stride) {
  const int lNW = up[x - 1], lNE = up[x + 1], lSW = down[x - 1], lSE = down[x + 1], lM = mid[x];
  const int lo = std::min(std::min(std::min(lM, lNW), std::min(lNE, lSW)), lSE);
  const int hi = std::max(std::max(std::max(lM, lNW), std::max(lNE, lSW)), lSE);
  const float nw = lNW / 255.0f, ne = lNE / 255.0f, sw = lSW / 255.0f, se = lSE / 255.0f;
  // along the edge (perpendicular to the luma gradient), y downwards
  float dx = -((nw + ne) - (sw + se));
  float dy = -((nw + sw) - (ne + se));
  const float reduce = std::max((nw + ne + sw + se) * (0.25f * kReduceMul), kReduceMin);
  const float rcp = 1.0f / (std::min(std::abs(dx), std::abs(dy)) + reduce);
  dx = std::clamp(dx * rcp, -kSpanMax, kSpanMax);
  dy = std::clamp(dy * rcp, -kSpanMax, kSpanMax);
  float a1[3], a2[3], b1[3], b2[3];
  src.bilinear(x + dx * (1.0f / 3.0f - 0.5f), y + dy * (1.0f / 3.0f - 0.5f), a1);
  src.bilinear(x + dx * (2.0f / 3.0f - 0.5f), y + dy * (2.0f / 3.0f - 0.5f), a2);
  src.bilinear(x - dx * 0.5f, y - dy * 0.5f, b1);
  src.bilinear(x + dx * 0.5f, y + dy * 0.5f, b2);
  float A[3], B[3];
  for (int k = 0; k < 3; ++k) {
    A[k] = 0.5f * (a1[k] + a2[k]);
    B[k] = 0.5f * A[k] + 0.25f * (b1[k] + b2[k]);
  }
  const float lB = luma_of(B);
  const float* out = (lB < lo || lB > hi) ? A : B;
  std::uint8_t* d = rgb + static_cast<size_t>(y) * stride + static_cast<size_t>(x) * 3;
  for (int k = 0; k < 3; ++k) d[k] = static_cast<std::uint8_t>(std::clamp(out[k], 0.0f, 255.0f) + 0.5f);
}

}  // namespace

void finish_frame(const std::uint8_t* rgba, int w, int h, bool fxaa, const std::vector<PixelRect>& keep,
                  std::uint8_t* rgb) {
  finish_frame(rgba, w, h, fxaa, keep, rgb, static_cast<size_t>(w) * 3);
}

// An AVX2 build of the whole pass beside the baseline one, picked at load time
// where the CPU has it: the byte loops above and below vectorise twice as
// wide, and the RGBA -> RGB copy at all (it needs byte shuffles): 3.05 -> 2.64 ms
// per 720p frame in a microbenchmark, the same bytes (no FMA: the blend's
// floats round as in the baseline build).
#if defined(__GNUC__) && defined(__x86_64__)
__attribute__((target_clones("avx2", "default")))
#endif
void finish_frame(const std::uint8_t* rgba, int w, int h, bool fxaa, const std::vector<PixelRect>& keep,
                  std::uint8_t* rgb, size_t stride) {
  // one pass over the source: flip, RGBA -> RGB, and (for FXAA) the luma and
  // edge flag of every pixel with a one-pixel clamped border
  const int lw = w + 2;
  thread_local std::vector<std::uint8_t> L, F, col, edge;  // scratch, kept between frames
  if (fxaa) {
    L.resize(static_cast<size_t>(lw) * (h + 2));
    F.resize(L.size());
    col.resize(static_cast<size_t>(lw));  // flags of 3 rows, ORed per column
    edge.resize(static_cast<size_t>(w) + 8);  // the pixels of a row that pass the edge test
  }
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* s = rgba + static_cast<size_t>(h - 1 - y) * w * 4;
    std::uint8_t* d = rgb + static_cast<size_t>(y) * stride;
    if (!fxaa) {
      rgba_to_rgb(s, d, w);
      continue;
    }
    std::uint8_t* __restrict l = &L[static_cast<size_t>(y + 1) * lw + 1];
    std::uint8_t* __restrict f = &F[static_cast<size_t>(y + 1) * lw + 1];
    const std::uint8_t* __restrict sr = s;
    for (int x = 0; x < w; ++x) {  // vectorised: separate from the copy below
      const std::uint8_t* p = sr + 4 * x;
      l[x] = static_cast<std::uint8_t>((77 * p[0] + 150 * p[1] + 29 * p[2]) >> 8);
      f[x] = p[3] >= kFlagAlpha;
    }
    rgba_to_rgb(s, d, w);
    l[-1] = l[0];
    l[w] = l[w - 1];
    f[-1] = f[0];
    f[w] = f[w - 1];
  }
  if (!fxaa) return;
  std::copy_n(&L[static_cast<size_t>(lw)], lw, &L[0]);
  std::copy_n(&L[static_cast<size_t>(h) * lw], lw, &L[static_cast<size_t>(h + 1) * lw]);
  std::copy_n(&F[static_cast<size_t>(lw)], lw, &F[0]);
  std::copy_n(&F[static_cast<size_t>(h) * lw], lw, &F[static_cast<size_t>(h + 1) * lw]);

  const Src src{rgba, w, h};
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* fu = &F[static_cast<size_t>(y) * lw];
    const std::uint8_t* fm = fu + lw;
    const std::uint8_t* fd = fm + lw;
    std::uint8_t any = 0;  // an OR reduction, which vectorises (a bool does not)
    std::uint8_t* __restrict cw = col.data();
    for (int i = 0; i < lw; ++i) {
      cw[i] = static_cast<std::uint8_t>(fu[i] | fm[i] | fd[i]);
      any |= cw[i];
    }
    if (!any) continue;
    for (const PixelRect& r : keep)
      if (y >= r.y0 && y < r.y1)
        for (int x = std::max(0, r.x0); x < std::min(w, r.x1); ++x) col[x] = col[x + 1] = col[x + 2] = 0;
    const std::uint8_t* up = &L[static_cast<size_t>(y) * lw + 1];
    const std::uint8_t* mid = up + lw;
    const std::uint8_t* down = mid + lw;
    // the edge test for the whole row first: most pixels fail it, and the
    // blend below runs only where it passed (about 4% of a 720p frame)
    std::uint8_t* __restrict e = edge.data();
    edge_row(up, mid, down, col.data(), e, w);
    std::fill_n(e + w, 8, std::uint8_t{0});
    for (int x = 0; x < w; ++x) {
      if (!e[x]) {
        std::uint64_t eight;  // skip 8 pixels at a time where none passed
        std::memcpy(&eight, e + x, 8);
        if (eight == 0) x += 7;
        continue;
      }
      blend(src, up, mid, down, x, y, rgb, stride);
    }
  }
}

}  // namespace loopsim::render

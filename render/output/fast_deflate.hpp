// A deflate encoder for rendered frames (PngCompression::Fast, image.hpp).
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
#pragma once

#include <cstddef>
#include <cstdint>

namespace loopsim::render {
// v at p[0..4), big-endian (PNG's and zlib's byte order).
inline void put_u32(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}
}  // namespace loopsim::render

namespace loopsim::render::fastdeflate {

// The most bytes compress() writes for n input bytes.
size_t bound(size_t n);

// A zlib stream of p[0..n) with matches at distance 3 and `row` only (row <= 32768).
// `out` must hold bound(n) bytes. Returns the stream's size.
size_t compress(const std::uint8_t* p, size_t n, size_t row, std::uint8_t* out);

}  // namespace loopsim::render::fastdeflate

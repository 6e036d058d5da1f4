// A rendered frame on its way to the writers: the RGBA8 pixels as read back
// from OpenGL (bottom row first) and, once a worker has finished it
// (postprocess.hpp), the final top-down RGB image, laid out as PNG scanlines
// (each row a filter byte 0, then 3 * width bytes): the deflate input itself,
// so that the encoder copies nothing (image.hpp: encode_png_scanlines). Frames come from a pool so
// that a long render does not allocate two new buffers per frame.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "render/output/postprocess.hpp"

namespace loopsim::render {

struct Frame {
  long index = 0;
  int width = 0, height = 0;
  bool fxaa = false;
  std::vector<PixelRect> keep;    // not anti-aliased (overlay panels)
  std::vector<std::uint8_t> rgba; // from OpenGL
  std::vector<std::uint8_t> rgb;  // final: height rows of stride() bytes, the pixels from byte 1 on
  size_t stride() const { return static_cast<size_t>(width) * 3 + 1; }
};

class FramePool {
 public:
  // A frame of the given size; it returns to the pool when the last holder lets go.
  std::shared_ptr<Frame> acquire(int width, int height) {
    std::unique_ptr<Frame> f;
    {
      std::lock_guard<std::mutex> lock(state_->mutex);
      if (!state_->free.empty()) {
        f = std::move(state_->free.back());
        state_->free.pop_back();
      }
    }
    if (!f) f = std::make_unique<Frame>();
    f->width = width;
    f->height = height;
    f->rgba.resize(static_cast<size_t>(width) * height * 4);
    f->rgb.resize(f->stride() * height);
    std::weak_ptr<State> pool = state_;
    return std::shared_ptr<Frame>(f.release(), [pool](Frame* p) {
      if (auto s = pool.lock()) {
        std::lock_guard<std::mutex> lock(s->mutex);
        s->free.emplace_back(p);
      } else {
        delete p;
      }
    });
  }

 private:
  struct State {
    std::mutex mutex;
    std::vector<std::unique_ptr<Frame>> free;
  };
  std::shared_ptr<State> state_ = std::make_shared<State>();
};

}  // namespace loopsim::render

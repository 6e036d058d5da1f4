// An on-screen OpenGL context: a GLFW 3 window with a core 3.3 context on the
// display's GL (GLX; llvmpipe under Xvfb). The drawing is FrameDraw's, the same
// as in the OSMesa context of `loopsim render`.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

struct GLFWwindow;

namespace loopsim::render {

// No display to open a window on (no DISPLAY / WAYLAND_DISPLAY, or the window
// could not be created); the message says why.
struct NoDisplay : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class GlfwWindow {
 public:
  // samples: 0 or 4 (multisampled default framebuffer).
  GlfwWindow(int width, int height, const std::string& title, int samples);
  ~GlfwWindow();
  GlfwWindow(const GlfwWindow&) = delete;
  GlfwWindow& operator=(const GlfwWindow&) = delete;

  GLFWwindow* handle() const { return window_; }
  void make_current();
  bool should_close() const;
  void request_close();
  void swap();
  void framebuffer_size(int& width, int& height) const;
  // The back buffer's pixels (RGBA8, row 0 = bottom) after the frame is drawn.
  void read_back(std::uint8_t* rgba, int width, int height) const;
  std::string renderer() const;  // GL_RENDERER and GL_VERSION

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace loopsim::render

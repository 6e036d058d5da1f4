#include "render/backends/context_glfw.hpp"

#include <cstdlib>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "render/gl/gl.hpp"

namespace loopsim::render {
namespace {

std::string g_glfw_error;  // the last GLFW error, for the NoDisplay message
void on_glfw_error(int, const char* what) { g_glfw_error = what ? what : "?"; }

bool env_set(const char* name) {
  const char* v = std::getenv(name);
  return v && *v;
}

}  // namespace

GlfwWindow::GlfwWindow(int width, int height, const std::string& title, int samples) {
  if (!env_set("DISPLAY") && !env_set("WAYLAND_DISPLAY"))
    throw NoDisplay("no display: DISPLAY and WAYLAND_DISPLAY are unset");
  glfwSetErrorCallback(on_glfw_error);
  if (!glfwInit()) throw NoDisplay("no display: GLFW cannot start (" + g_glfw_error + ")");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_DEPTH_BITS, 24);
  glfwWindowHint(GLFW_STENCIL_BITS, 8);
  glfwWindowHint(GLFW_SAMPLES, samples);
  window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!window_) {
    glfwTerminate();
    throw NoDisplay("no window: GLFW cannot create a " + std::to_string(width) + "x" + std::to_string(height) +
                    " OpenGL 3.3 core window (" + g_glfw_error + ")");
  }
  make_current();
  glfwSwapInterval(0);  // the viewer paces itself (app/view/viewer.cpp)
}

GlfwWindow::~GlfwWindow() {
  if (window_) glfwDestroyWindow(window_);
  glfwTerminate();
}

void GlfwWindow::make_current() { glfwMakeContextCurrent(window_); }
bool GlfwWindow::should_close() const { return glfwWindowShouldClose(window_); }
void GlfwWindow::request_close() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }
void GlfwWindow::swap() { glfwSwapBuffers(window_); }
void GlfwWindow::framebuffer_size(int& width, int& height) const { glfwGetFramebufferSize(window_, &width, &height); }

void GlfwWindow::read_back(std::uint8_t* rgba, int width, int height) const {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  glReadBuffer(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
}

std::string GlfwWindow::renderer() const {
  const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const char* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(r ? r : "?") + ", OpenGL " + (v ? v : "?");
}

}  // namespace loopsim::render

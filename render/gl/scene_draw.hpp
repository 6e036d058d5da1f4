// Draws a mechanism's items (mechanism_view.hpp) with depth, lighting and
// shadows into the bound framebuffer: a sky gradient, a ground with a grid,
// planar shadows of every part on the ground and on the base plate, and
// Blinn-Phong shaded solids (key light, camera fill, sky/ground ambient), and
// last the ghost items (DrawItem::ghost) as one translucent layer without shadows.
// The background (sky, ground, base plate, the fixed parts and their shadows)
// does not change while the camera stays: it is drawn once into a cached
// framebuffer, which saves about half of llvmpipe's work per frame. Each frame
// copies it (colour, depth, stencil) into a working framebuffer of the same
// formats with glCopyImageSubData (a plain memory copy on llvmpipe), draws the
// moving parts there and blits only the colour into the bound framebuffer (or
// leaves the frame there for the caller to read back: `loopsim render`): a
// depth-stencil glBlitFramebuffer into OSMesa's buffer cost ~5 ms of llvmpipe
// CPU per 720p frame, the copies and the colour blit ~1 ms. Needs a current
// GL context with a depth and stencil buffer.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "render/gl/camera.hpp"
#include "render/gl/gl_objects.hpp"
#include "render/gl/mechanism_view.hpp"
#include "render/output/postprocess.hpp"

namespace loopsim::render {

class SceneDraw {
 public:
  explicit SceneDraw(const MechanismLayout& view);
  ~SceneDraw();
  // Draws into the bound framebuffer. With `leave_in_work`, the frame may
  // instead be left in the working framebuffer (no colour blit: the caller
  // reads it back from there); returns the framebuffer that holds the frame,
  // which is bound on return.
  // `stamps` (top-down pixel rects, the overlay's opaque panel interiors:
  // Overlay::stamps()) are held in the cached background as white at the
  // near plane with no shadow receiver, so that the moving parts are neither
  // shaded nor shadowed under them and the overlay need not fill them
  // (stamped() says whether they were; not with multisampling).
  GLuint draw(const std::vector<DrawItem>& items, const Camera& camera, int width, int height,
              bool leave_in_work = false, const std::vector<PixelRect>* stamps = nullptr);
  bool stamped() const { return stamped_; }

 private:
  struct Receiver {
    Eigen::Vector3d n;  // plane n . x = d
    double d;
    int stencil;        // pixels of this receiver carry this stencil value
  };
  enum class Pass { BasePlate, FixedShadows, FixedSolids, MovingShadows, MovingSolids, Ghost };
  void draw_items(const Program& p, const std::vector<DrawItem>& items, Pass pass);
  void draw_background(const std::vector<DrawItem>& items, const Eigen::Matrix4f& vp, const Eigen::Vector3f& eye,
                       const Eigen::Vector3f& up, int height);
  void draw_moving(const std::vector<DrawItem>& items, const Eigen::Matrix4f& vp, const Eigen::Vector3f& eye,
                   const Eigen::Vector3f& up);
  void draw_ghost(const std::vector<DrawItem>& items);
  void draw_shadows(const std::vector<DrawItem>& items, const Eigen::Matrix4f& vp, Pass pass);
  void make_cache(int width, int height);
  void stamp(const std::vector<PixelRect>& rects, int height);
  static void make_target(GLuint& fbo, GLuint rb[2], int width, int height);
  // The mesh of an item: cylinders, cones and spheres with as many facets as
  // their size on screen needs (a silhouette within about half a pixel of the
  // true outline; shadows coarser), the other shapes as they are.
  const GpuMesh& mesh(const DrawItem& it, bool shadow) const;

  const MechanismLayout& view_;
  std::unique_ptr<Program> solid_, shadow_, grid_, sky_;
  std::array<std::unique_ptr<GpuMesh>, 6> meshes_;
  static constexpr int kLods = 5;  // facets around: 8, 12, 16, 24, 32
  std::array<std::array<std::unique_ptr<GpuMesh>, kLods>, 3> round_;  // cylinder, sphere, cone
  Eigen::Vector3f eye_ = Eigen::Vector3f::Zero();
  float px_per_rad_ = 1.0f;  // pixels per unit of (size / distance) at the frame's centre
  std::unique_ptr<GpuMesh> ground_;
  GLuint empty_vao_ = 0;
  Eigen::Vector3f light_;  // towards the key light, world
  std::vector<Receiver> receivers_;
  // the background of the last camera (colour, depth, stencil)
  GLuint cache_fbo_ = 0, cache_rb_[2] = {0, 0};
  // where the moving parts are drawn over a copy of the background
  GLuint work_fbo_ = 0, work_rb_[2] = {0, 0};
  bool copy_image_ = false;  // glCopyImageSubData (OpenGL 4.3); without it, one blit of all three buffers
  int cache_w_ = 0, cache_h_ = 0;
  std::vector<PixelRect> cache_stamps_;  // what the cached background holds
  bool stamped_ = false;
  Eigen::Matrix4f cache_vp_ = Eigen::Matrix4f::Zero();
};

}  // namespace loopsim::render

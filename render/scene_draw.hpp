// Draws a mechanism's items (mechanism_view.hpp) with depth, lighting and
// shadows into the bound framebuffer: a sky gradient, a ground with a grid,
// planar shadows of every part on the ground and on the base plate, and
// Blinn-Phong shaded solids (key light, camera fill, sky/ground ambient), and
// last the ghost items (DrawItem::ghost) as one translucent layer without shadows.
// The background (sky, ground, base plate, the fixed parts and their shadows)
// does not change while the camera stays: it is drawn once into a cached
// framebuffer and copied in every frame (a blit), which saves about half of
// llvmpipe's work per frame. Needs a current GL context with a depth and
// stencil buffer.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "render/camera.hpp"
#include "render/gl_objects.hpp"
#include "render/mechanism_view.hpp"

namespace loopsim::render {

class SceneDraw {
 public:
  explicit SceneDraw(const MechanismView& view);
  ~SceneDraw();
  void draw(const std::vector<DrawItem>& items, const Camera& camera, int width, int height);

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
  const GpuMesh& mesh(Shape s) const { return *meshes_[static_cast<int>(s)]; }
  const GpuMesh& shadow_mesh(Shape s) const {
    const auto& m = shadow_meshes_[static_cast<int>(s)];
    return m ? *m : mesh(s);
  }

  const MechanismView& view_;
  std::unique_ptr<Program> solid_, shadow_, grid_, sky_;
  std::array<std::unique_ptr<GpuMesh>, 6> meshes_, shadow_meshes_;
  std::unique_ptr<GpuMesh> ground_;
  GLuint empty_vao_ = 0;
  Eigen::Vector3f light_;  // towards the key light, world
  std::vector<Receiver> receivers_;
  // the background of the last camera (colour, depth, stencil)
  GLuint cache_fbo_ = 0, cache_rb_[2] = {0, 0};
  int cache_w_ = 0, cache_h_ = 0;
  Eigen::Matrix4f cache_vp_ = Eigen::Matrix4f::Zero();
};

}  // namespace loopsim::render

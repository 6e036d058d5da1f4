#include "render/gl/scene_draw.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "render/gl/shaders.hpp"

namespace loopsim::render {
namespace {

// [SECTION] materials -------------------------------------------------------------

struct MaterialDef {
  float r, g, b;  // sRGB
  float specular, shininess;
};
constexpr MaterialDef kMaterials[] = {
    {0.74f, 0.76f, 0.79f, 0.35f, 40.f},  // Link: anodised aluminium
    {0.88f, 0.89f, 0.91f, 0.75f, 90.f},  // Rod: chrome
    {0.18f, 0.34f, 0.62f, 0.45f, 50.f},  // Joint: passive, steel blue
    {0.97f, 0.46f, 0.05f, 0.40f, 40.f},  // Actuated: orange
    {0.30f, 0.50f, 0.54f, 0.25f, 30.f},  // Platform: slate teal
    {0.50f, 0.52f, 0.55f, 0.15f, 20.f},  // Base: mid grey
    {0.86f, 0.14f, 0.12f, 0.30f, 30.f},  // AxisX
    {0.16f, 0.66f, 0.20f, 0.30f, 30.f},  // AxisY
    {0.14f, 0.32f, 0.90f, 0.30f, 30.f},  // AxisZ
    {0.64f, 0.36f, 0.90f, 0.60f, 60.f},  // Ghost: violet glass (the ODE world)
};
static_assert(sizeof(kMaterials) / sizeof(kMaterials[0]) == static_cast<size_t>(Material::Count));

Eigen::Vector3f linear(float r, float g, float b) { return Eigen::Vector3f(r * r, g * g, b * b); }  // gamma 2

const Eigen::Vector3f kSkyTop(0.72f, 0.78f, 0.86f), kSkyBottom(0.95f, 0.96f, 0.97f);
const Eigen::Vector3f kGround(0.90f, 0.90f, 0.88f);  // display space
constexpr float kShadowStrength = 0.30f;
constexpr int kLodFacets[] = {8, 12, 16, 24, 32};  // SceneDraw::kLods levels of the round meshes
constexpr float kPiF = 3.14159265f;
constexpr float kGhostOpacity = 0.38f;

// Projects along the light direction L (towards the light) onto the plane n . x = d.
Eigen::Matrix4f planar_shadow(const Eigen::Vector3d& L, const Eigen::Vector3d& n, double d) {
  const double nl = n.dot(L);
  Eigen::Matrix4d S = Eigen::Matrix4d::Identity();
  S.topLeftCorner<3, 3>() -= L * n.transpose() / nl;
  S.topRightCorner<3, 1>() = L * d / nl;
  return S.cast<float>();
}

MeshData ground_quad(const MechanismLayout& v, double half) {
  const Eigen::Vector3d n = v.ground_normal();
  const Eigen::Vector3d c = v.centre() + n * (v.ground_offset() - n.dot(v.centre()));
  const Eigen::Vector3d u = Eigen::Vector3d::UnitX() * half, w = Eigen::Vector3d::UnitY() * half;
  MeshData m;
  const Eigen::Vector3d corners[4] = {c - u - w, c + u - w, c + u + w, c - u + w};
  for (const Eigen::Vector3d& p : corners)
    m.vertices.push_back({{float(p.x()), float(p.y()), float(p.z())}, {float(n.x()), float(n.y()), float(n.z())}});
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

}  // namespace

SceneDraw::SceneDraw(const MechanismLayout& v) : view_(v) {
  solid_ = std::make_unique<Program>("solid", shaders::kSolidVs, shaders::kSolidFs);
  shadow_ = std::make_unique<Program>("shadow", shaders::kSolidVs, shaders::kShadowFs);
  grid_ = std::make_unique<Program>("grid", shaders::kSolidVs, shaders::kGridFs);
  sky_ = std::make_unique<Program>("sky", shaders::kSkyVs, shaders::kSkyFs);
  for (int l = 0; l < kLods; ++l) {
    const int n = kLodFacets[l];
    round_[0][l] = std::make_unique<GpuMesh>(cylinder_mesh(n));
    round_[1][l] = std::make_unique<GpuMesh>(sphere_mesh(n, std::max(6, (n * 3) / 5)));
    round_[2][l] = std::make_unique<GpuMesh>(cone_mesh(n));
  }
  meshes_[static_cast<int>(Shape::Box)] = std::make_unique<GpuMesh>(box_mesh());
  meshes_[static_cast<int>(Shape::Platform)] =
      std::make_unique<GpuMesh>(prism_mesh(v.platform_outline(), v.corner_round(), 8));
  meshes_[static_cast<int>(Shape::Base)] =
      std::make_unique<GpuMesh>(v.planar() ? box_mesh() : prism_mesh(v.base_outline(), 0.15 * v.extent(), 8));
  ground_ = std::make_unique<GpuMesh>(ground_quad(v, 4.0 * v.extent()));
  glGenVertexArrays(1, &empty_vao_);
  GLint major = 0, minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  copy_image_ = major > 4 || (major == 4 && minor >= 3);

  // key light from above, in front and to the side: planar from the viewer's upper left
  const Eigen::Vector3d L = v.planar() ? Eigen::Vector3d(-0.35, 0.55, 1.0).normalized()
                                       : Eigen::Vector3d(0.25, -0.45, 1.0).normalized();
  light_ = L.cast<float>();
  receivers_.push_back({v.ground_normal(), v.ground_offset(), 4});
  if (!v.planar()) receivers_.push_back({v.ground_normal(), v.ground_offset() + 2 * v.base_half_thickness(), 1});
}

SceneDraw::~SceneDraw() {
  glDeleteVertexArrays(1, &empty_vao_);
  for (GLuint* fbo : {&cache_fbo_, &work_fbo_})
    if (*fbo) glDeleteFramebuffers(1, fbo);
  for (GLuint* rb : {cache_rb_, work_rb_})
    if (rb[0]) glDeleteRenderbuffers(2, rb);
}

const GpuMesh& SceneDraw::mesh(const DrawItem& it, bool shadow) const {
  int k = -1;
  switch (it.shape) {
    case Shape::Cylinder: k = 0; break;
    case Shape::Sphere: k = 1; break;
    case Shape::Cone: k = 2; break;
    default: return *meshes_[static_cast<int>(it.shape)];
  }
  // radius and centre of the unit primitive under the model matrix (meshes.hpp:
  // cylinders and cones run along +z from 0 to 1, spheres are centred)
  const Eigen::Vector3f x = it.model.col(0).head<3>(), y = it.model.col(1).head<3>();
  const float r = std::max(x.norm(), y.norm());
  Eigen::Vector3f c = it.model.col(3).head<3>();
  if (k != 1) c += 0.5f * it.model.col(2).head<3>();
  const float r_px = px_per_rad_ * r / std::max((c - eye_).norm() - r, 1e-6f);
  // a polygon of n sides is within r (1 - cos(pi / n)) ~ 4.9 r / n^2 of its
  // circle: n >= pi sqrt(2 r_px) keeps that under 1/4 px (a shadow: 1 px)
  const float need = kPiF * std::sqrt((shadow ? 0.5f : 2.0f) * r_px);
  int l = 0;
  while (l + 1 < kLods && static_cast<float>(kLodFacets[l]) < need) ++l;
  return *round_[k][l];
}

void SceneDraw::draw_items(const Program& p, const std::vector<DrawItem>& items, Pass pass) {
  const GLint u_model = p.uniform("u_model"), u_nm = p.uniform("u_normal_matrix");
  const GLint u_albedo = p.uniform("u_albedo"), u_spec = p.uniform("u_specular"), u_shin = p.uniform("u_shininess");
  const bool shadow = pass == Pass::FixedShadows || pass == Pass::MovingShadows;
  const bool fixed = pass == Pass::FixedShadows || pass == Pass::FixedSolids;
  for (const DrawItem& it : items) {
    const bool base = it.shape == Shape::Base;
    if (it.ghost != (pass == Pass::Ghost)) continue;
    if (pass != Pass::Ghost && (pass == Pass::BasePlate ? !base : (base || it.fixed != fixed))) continue;
    set_uniform(u_model, it.model);
    if (shadow) {
      mesh(it, true).draw();
      continue;
    }
    const Eigen::Matrix3f nm = it.model.topLeftCorner<3, 3>().inverse().transpose();
    set_uniform(u_nm, nm);
    const MaterialDef& m = kMaterials[static_cast<int>(it.material)];
    set_uniform(u_albedo, it.has_colour() ? linear(it.colour.x(), it.colour.y(), it.colour.z()) : linear(m.r, m.g, m.b));
    set_uniform(u_spec, m.specular);
    set_uniform(u_shin, m.shininess);
    mesh(it, false).draw();
  }
}

GLuint SceneDraw::draw(const std::vector<DrawItem>& items, const Camera& cam, int width, int height,
                       bool leave_in_work, const std::vector<PixelRect>* stamps) {
  stamped_ = false;
  GLint target = 0, samples = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target);
  glGetIntegerv(GL_SAMPLES, &samples);
  const Eigen::Matrix4f vp = cam.projection(double(width) / height) * cam.view();
  const Eigen::Vector3f eye = cam.eye().cast<float>(), up = cam.up().cast<float>();
  eye_ = eye;
  px_per_rad_ = 0.5f * static_cast<float>(height) * cam.projection(double(width) / height)(1, 1);
  glViewport(0, 0, width, height);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);

  if (samples > 0) {  // a multisampled target cannot take a blit from the single-sampled cache
    draw_background(items, vp, eye, up, height);
  } else {
    // the background (sky, ground, base and its shadows) is the same every frame
    // while the camera stays: draw it once, then copy it in
    static const std::vector<PixelRect> kNone;
    const std::vector<PixelRect>& want = stamps ? *stamps : kNone;
    if (!cache_fbo_ || cache_w_ != width || cache_h_ != height || !(cache_vp_ == vp) || want != cache_stamps_) {
      make_cache(width, height);
      glBindFramebuffer(GL_FRAMEBUFFER, cache_fbo_);
      draw_background(items, vp, eye, up, height);
      stamp(want, height);
      cache_vp_ = vp;
      cache_stamps_ = want;
    }
    stamped_ = !want.empty();
    if (!copy_image_) {
      glBindFramebuffer(GL_READ_FRAMEBUFFER, cache_fbo_);
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
      glBlitFramebuffer(0, 0, width, height, 0, 0, width, height,
                        GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT, GL_NEAREST);
      glBindFramebuffer(GL_FRAMEBUFFER, target);
      draw_moving(items, vp, eye, up);
      glBindVertexArray(0);
      return static_cast<GLuint>(target);
    }
    for (int i = 0; i < 2; ++i)
      glCopyImageSubData(cache_rb_[i], GL_RENDERBUFFER, 0, 0, 0, 0, work_rb_[i], GL_RENDERBUFFER, 0, 0, 0, 0, width,
                         height, 1);
    glBindFramebuffer(GL_FRAMEBUFFER, work_fbo_);
    draw_moving(items, vp, eye, up);
    glBindVertexArray(0);
    if (leave_in_work) return work_fbo_;  // the colour blit costs ~2 ms of llvmpipe per 720p frame
    glBindFramebuffer(GL_READ_FRAMEBUFFER, work_fbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
    glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, target);
    return static_cast<GLuint>(target);
  }
  draw_moving(items, vp, eye, up);
  glBindVertexArray(0);
  return static_cast<GLuint>(target);
}

// Opaque white at the near plane (depth 0: every later fragment fails the
// depth test) and stencil 0 (no shadow receiver).
void SceneDraw::stamp(const std::vector<PixelRect>& rects, int height) {
  if (rects.empty()) return;
  GLfloat colour[4];
  glGetFloatv(GL_COLOR_CLEAR_VALUE, colour);
  glEnable(GL_SCISSOR_TEST);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(GL_TRUE);
  glStencilMask(0xff);
  glClearColor(1.0f, 1.0f, 1.0f, 1.0f);
  glClearDepth(0.0);
  glClearStencil(0);
  for (const PixelRect& r : rects) {
    glScissor(r.x0, height - r.y1, r.x1 - r.x0, r.y1 - r.y0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
  }
  glClearDepth(1.0);
  glClearColor(colour[0], colour[1], colour[2], colour[3]);
  glDisable(GL_SCISSOR_TEST);
}

void SceneDraw::make_target(GLuint& fbo, GLuint rb[2], int width, int height) {
  if (!fbo) {
    glGenFramebuffers(1, &fbo);
    glGenRenderbuffers(2, rb);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glBindRenderbuffer(GL_RENDERBUFFER, rb[0]);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[0]);
  glBindRenderbuffer(GL_RENDERBUFFER, rb[1]);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, rb[1]);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("the background framebuffer is incomplete");
}

void SceneDraw::make_cache(int width, int height) {
  if (cache_fbo_ && cache_w_ == width && cache_h_ == height) return;
  make_target(cache_fbo_, cache_rb_, width, height);
  make_target(work_fbo_, work_rb_, width, height);
  cache_w_ = width;
  cache_h_ = height;
}

void SceneDraw::draw_background(const std::vector<DrawItem>& items, const Eigen::Matrix4f& vp,
                                const Eigen::Vector3f& eye, const Eigen::Vector3f& up, int height) {
  glClearDepth(1.0);
  glClearStencil(0);
  glClear(GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);

  // 1. ground, marking its pixels in the stencil buffer as a shadow receiver
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glEnable(GL_STENCIL_TEST);
  glStencilFunc(GL_ALWAYS, receivers_[0].stencil, 0xff);
  glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
  grid_->use();
  set_uniform(grid_->uniform("u_view_proj"), vp);
  set_uniform(grid_->uniform("u_model"), Eigen::Matrix4f(Eigen::Matrix4f::Identity()));
  set_uniform(grid_->uniform("u_normal_matrix"), Eigen::Matrix3f(Eigen::Matrix3f::Identity()));
  {
    const Eigen::Vector3d n = view_.ground_normal();
    const Eigen::Vector3d c = view_.centre() + n * (view_.ground_offset() - n.dot(view_.centre()));
    set_uniform(grid_->uniform("u_centre"), Eigen::Vector3f(c.cast<float>()));
    set_uniform(grid_->uniform("u_axis_u"), Eigen::Vector3f(1, 0, 0));
    set_uniform(grid_->uniform("u_axis_v"), Eigen::Vector3f(0, 1, 0));
    set_uniform(grid_->uniform("u_minor"), 0.1f);
    set_uniform(grid_->uniform("u_major"), 0.5f);
    set_uniform(grid_->uniform("u_fade0"), float(1.6 * view_.extent()));
    set_uniform(grid_->uniform("u_fade1"), float(3.6 * view_.extent()));
    set_uniform(grid_->uniform("u_colour"), kGround);
    set_uniform(grid_->uniform("u_sky_top"), kSkyTop);
    set_uniform(grid_->uniform("u_sky_bottom"), kSkyBottom);
    set_uniform(grid_->uniform("u_inv_height"), 1.0f / height);
  }
  ground_->draw();

  // 2. base plate, the second receiver
  solid_->use();
  set_uniform(solid_->uniform("u_view_proj"), vp);
  set_uniform(solid_->uniform("u_light"), light_);
  set_uniform(solid_->uniform("u_eye"), eye);
  set_uniform(solid_->uniform("u_up"), up);
  if (receivers_.size() > 1) glStencilFunc(GL_ALWAYS, receivers_[1].stencil, 0xff);
  draw_items(*solid_, items, Pass::BasePlate);

  // 3. shadows of the fixed parts, 4. the fixed parts
  draw_shadows(items, vp, Pass::FixedShadows);
  solid_->use();
  draw_items(*solid_, items, Pass::FixedSolids);

  // 5. sky, at the far plane: shaded only where nothing else was drawn
  glDepthFunc(GL_LEQUAL);
  glDepthMask(GL_FALSE);
  sky_->use();
  set_uniform(sky_->uniform("u_top"), kSkyTop);
  set_uniform(sky_->uniform("u_bottom"), kSkyBottom);
  glBindVertexArray(empty_vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
}

void SceneDraw::draw_moving(const std::vector<DrawItem>& items, const Eigen::Matrix4f& vp, const Eigen::Vector3f& eye,
                            const Eigen::Vector3f& up) {
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  draw_shadows(items, vp, Pass::MovingShadows);
  solid_->use();
  set_uniform(solid_->uniform("u_view_proj"), vp);
  set_uniform(solid_->uniform("u_light"), light_);
  set_uniform(solid_->uniform("u_eye"), eye);
  set_uniform(solid_->uniform("u_up"), up);
  draw_items(*solid_, items, Pass::MovingSolids);
  if (std::any_of(items.begin(), items.end(), [](const DrawItem& it) { return it.ghost; })) draw_ghost(items);
}

// One translucent layer: the ghost's depth first (no colour), then its colour
// where its nearest surface is, blended over what is behind it. Overlapping
// ghost parts do not darken each other, and the solid mechanism inside the
// ghost shows through it. The alpha channel keeps 1 (the FXAA edge flag).
void SceneDraw::draw_ghost(const std::vector<DrawItem>& items) {
  glEnable(GL_DEPTH_TEST);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  draw_items(*solid_, items, Pass::Ghost);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(GL_FALSE);
  glDepthFunc(GL_LEQUAL);
  glEnable(GL_BLEND);
  glBlendColor(0.0f, 0.0f, 0.0f, kGhostOpacity);
  glBlendFuncSeparate(GL_CONSTANT_ALPHA, GL_ONE_MINUS_CONSTANT_ALPHA, GL_ONE, GL_ZERO);
  draw_items(*solid_, items, Pass::Ghost);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
}

// Every part flattened onto each receiver along the light; each receiver pixel
// darkened once (the stencil is incremented on the first hit, so fixed and
// moving shadows do not add up). Only the faces towards the light are needed:
// their projections cover the shadow.
void SceneDraw::draw_shadows(const std::vector<DrawItem>& items, const Eigen::Matrix4f& vp, Pass pass) {
  shadow_->use();
  set_uniform(shadow_->uniform("u_strength"), kShadowStrength);
  glEnable(GL_STENCIL_TEST);
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ZERO);  // alpha: the edge flag
  glDepthMask(GL_FALSE);
  glDepthFunc(GL_LEQUAL);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(-2.0f, -8.0f);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glStencilOp(GL_KEEP, GL_KEEP, GL_INCR);
  for (const Receiver& r : receivers_) {
    glStencilFunc(GL_EQUAL, r.stencil, 0xff);
    set_uniform(shadow_->uniform("u_view_proj"), Eigen::Matrix4f(vp * planar_shadow(light_.cast<double>(), r.n, r.d)));
    draw_items(*shadow_, items, pass);
  }
  glDisable(GL_CULL_FACE);
  glDisable(GL_POLYGON_OFFSET_FILL);
  glDisable(GL_BLEND);
  glDisable(GL_STENCIL_TEST);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
}

}  // namespace loopsim::render

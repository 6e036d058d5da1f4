// Small owners of OpenGL objects: a linked shader program and an indexed
// triangle mesh (position + normal). Need a current context.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "render/gl/gl.hpp"
#include "render/gl/meshes.hpp"

namespace loopsim::render {

class Program {
 public:
  Program(const char* name, const char* vertex_src, const char* fragment_src);
  ~Program();
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;
  void use() const { glUseProgram(id_); }
  GLint uniform(const char* name) const;  // -1 if absent (optimised away)
  GLuint id() const { return id_; }

 private:
  GLuint id_ = 0;
  std::string name_;
};

class GpuMesh {
 public:
  explicit GpuMesh(const MeshData& m);
  ~GpuMesh();
  GpuMesh(const GpuMesh&) = delete;
  GpuMesh& operator=(const GpuMesh&) = delete;
  void draw() const;

 private:
  GLuint vao_ = 0, vbo_ = 0, ibo_ = 0;
  GLsizei count_ = 0;
};

inline void set_uniform(GLint loc, const Eigen::Matrix4f& m) { glUniformMatrix4fv(loc, 1, GL_FALSE, m.data()); }
inline void set_uniform(GLint loc, const Eigen::Matrix3f& m) { glUniformMatrix3fv(loc, 1, GL_FALSE, m.data()); }
inline void set_uniform(GLint loc, const Eigen::Vector3f& v) { glUniform3fv(loc, 1, v.data()); }
inline void set_uniform(GLint loc, const Eigen::Vector4f& v) { glUniform4fv(loc, 1, v.data()); }
inline void set_uniform(GLint loc, float x) { glUniform1f(loc, x); }
inline void set_uniform(GLint loc, int x) { glUniform1i(loc, x); }

}  // namespace loopsim::render

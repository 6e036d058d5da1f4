#include "render/gl/gl_objects.hpp"

#include <stdexcept>

namespace loopsim::render {
namespace {

GLuint compile(const std::string& program, GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetShaderInfoLog(s, sizeof log - 1, nullptr, log);
    glDeleteShader(s);
    throw std::runtime_error("shader '" + program + "' (" + (type == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                             ") does not compile: " + log);
  }
  return s;
}

}  // namespace

Program::Program(const char* name, const char* vertex_src, const char* fragment_src) : name_(name) {
  const GLuint vs = compile(name_, GL_VERTEX_SHADER, vertex_src);
  const GLuint fs = compile(name_, GL_FRAGMENT_SHADER, fragment_src);
  id_ = glCreateProgram();
  glAttachShader(id_, vs);
  glAttachShader(id_, fs);
  glBindAttribLocation(id_, 0, "a_position");
  glBindAttribLocation(id_, 1, "a_normal");
  glLinkProgram(id_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(id_, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetProgramInfoLog(id_, sizeof log - 1, nullptr, log);
    glDeleteProgram(id_);
    throw std::runtime_error("shader '" + name_ + "' does not link: " + log);
  }
}

Program::~Program() { glDeleteProgram(id_); }

GLint Program::uniform(const char* name) const { return glGetUniformLocation(id_, name); }

GpuMesh::GpuMesh(const MeshData& m) : count_(static_cast<GLsizei>(m.indices.size())) {
  glGenVertexArrays(1, &vao_);
  glBindVertexArray(vao_);
  glGenBuffers(1, &vbo_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferData(GL_ARRAY_BUFFER, m.vertices.size() * sizeof(Vertex), m.vertices.data(), GL_STATIC_DRAW);
  glGenBuffers(1, &ibo_);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, m.indices.size() * sizeof(std::uint32_t), m.indices.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(offsetof(Vertex, p)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(offsetof(Vertex, n)));
  glBindVertexArray(0);
}

GpuMesh::~GpuMesh() {
  glDeleteBuffers(1, &ibo_);
  glDeleteBuffers(1, &vbo_);
  glDeleteVertexArrays(1, &vao_);
}

void GpuMesh::draw() const {
  glBindVertexArray(vao_);
  glDrawElements(GL_TRIANGLES, count_, GL_UNSIGNED_INT, nullptr);
}

}  // namespace loopsim::render

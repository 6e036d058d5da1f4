#include "render/gl/meshes.hpp"

#include <cmath>

#include <Eigen/Geometry>

namespace loopsim::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::uint32_t add(MeshData& m, double px, double py, double pz, double nx, double ny, double nz) {
  m.vertices.push_back({{float(px), float(py), float(pz)}, {float(nx), float(ny), float(nz)}});
  return static_cast<std::uint32_t>(m.vertices.size() - 1);
}

void tri(MeshData& m, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  m.indices.insert(m.indices.end(), {a, b, c});
}

// A flat cap: a fan from the centroid over a convex ring (x_i, y_i) at height z,
// facing +z or -z.
void cap(MeshData& m, const std::vector<Eigen::Vector2d>& ring, double z, bool up) {
  const double nz = up ? 1.0 : -1.0;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& p : ring) centre += p / static_cast<double>(ring.size());
  const std::uint32_t c = add(m, centre.x(), centre.y(), z, 0, 0, nz);
  const std::uint32_t first = static_cast<std::uint32_t>(m.vertices.size());
  for (const auto& p : ring) add(m, p.x(), p.y(), z, 0, 0, nz);
  const std::uint32_t n = static_cast<std::uint32_t>(ring.size());
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t a = first + i, b = first + (i + 1) % n;
    if (up) tri(m, c, a, b);
    else tri(m, c, b, a);
  }
}

std::vector<Eigen::Vector2d> circle(int segments) {
  std::vector<Eigen::Vector2d> r;
  for (int i = 0; i < segments; ++i) {
    const double a = 2 * kPi * i / segments;
    r.emplace_back(std::cos(a), std::sin(a));
  }
  return r;
}

}  // namespace

MeshData cylinder_mesh(int segments) {
  MeshData m;
  const auto ring = circle(segments);
  for (int i = 0; i <= segments; ++i) {
    const auto& p = ring[i % segments];
    add(m, p.x(), p.y(), 0, p.x(), p.y(), 0);
    add(m, p.x(), p.y(), 1, p.x(), p.y(), 0);
  }
  for (int i = 0; i < segments; ++i) {
    const std::uint32_t a = 2 * i, b = a + 1, c = a + 2, d = a + 3;
    tri(m, a, c, d);
    tri(m, a, d, b);
  }
  cap(m, ring, 1.0, true);
  cap(m, ring, 0.0, false);
  return m;
}

MeshData sphere_mesh(int slices, int stacks) {
  MeshData m;
  for (int j = 0; j <= stacks; ++j) {
    const double th = kPi * j / stacks;
    for (int i = 0; i <= slices; ++i) {
      const double ph = 2 * kPi * i / slices;
      const double x = std::sin(th) * std::cos(ph), y = std::sin(th) * std::sin(ph), z = std::cos(th);
      add(m, x, y, z, x, y, z);
    }
  }
  const int row = slices + 1;
  for (int j = 0; j < stacks; ++j)
    for (int i = 0; i < slices; ++i) {
      const std::uint32_t a = j * row + i, b = a + 1, c = a + row, d = c + 1;
      if (j > 0) tri(m, a, c, b);
      if (j < stacks - 1) tri(m, b, c, d);
    }
  return m;
}

MeshData box_mesh() {
  MeshData m;
  for (int axis = 0; axis < 3; ++axis)
    for (int s = -1; s <= 1; s += 2) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = s;
      const Eigen::Vector3d u = Eigen::Vector3d::Unit((axis + 1) % 3) * s;
      const Eigen::Vector3d v = n.cross(u);
      std::uint32_t idx[4];
      const double cu[4] = {-1, 1, 1, -1}, cv[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d p = n + cu[k] * u + cv[k] * v;
        idx[k] = add(m, p.x(), p.y(), p.z(), n.x(), n.y(), n.z());
      }
      tri(m, idx[0], idx[1], idx[2]);
      tri(m, idx[0], idx[2], idx[3]);
    }
  return m;
}

MeshData cone_mesh(int segments) {
  MeshData m;
  const auto ring = circle(segments);
  const double k = 1.0 / std::sqrt(2.0);  // slant normal of a 45-degree cone
  for (int i = 0; i < segments; ++i) {
    const auto& p = ring[i];
    const auto& q = ring[(i + 1) % segments];
    const Eigen::Vector2d h = (p + q).normalized();
    const std::uint32_t a = add(m, p.x(), p.y(), 0, p.x() * k, p.y() * k, k);
    const std::uint32_t b = add(m, q.x(), q.y(), 0, q.x() * k, q.y() * k, k);
    const std::uint32_t c = add(m, 0, 0, 1, h.x() * k, h.y() * k, k);
    tri(m, a, b, c);
  }
  cap(m, ring, 0.0, false);
  return m;
}

MeshData prism_mesh(const std::vector<Eigen::Vector2d>& polygon, double round, int corner_segments) {
  // outline: the polygon grown by `round`, each corner an arc about the corner
  std::vector<Eigen::Vector2d> outline, normals;
  const int n = static_cast<int>(polygon.size());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d prev = polygon[(i + n - 1) % n], p = polygon[i], next = polygon[(i + 1) % n];
    const Eigen::Vector2d e0 = (p - prev).normalized(), e1 = (next - p).normalized();
    const Eigen::Vector2d n0(e0.y(), -e0.x()), n1(e1.y(), -e1.x());  // outward (ccw polygon)
    if (round <= 0.0) {
      outline.push_back(p);
      normals.push_back((n0 + n1).normalized());
      continue;
    }
    const double a0 = std::atan2(n0.y(), n0.x());
    double a1 = std::atan2(n1.y(), n1.x());
    while (a1 < a0) a1 += 2 * kPi;
    for (int k = 0; k <= corner_segments; ++k) {
      const double a = a0 + (a1 - a0) * k / corner_segments;
      const Eigen::Vector2d d(std::cos(a), std::sin(a));
      outline.push_back(p + round * d);
      normals.push_back(d);
    }
  }
  MeshData m;
  const std::uint32_t m0 = static_cast<std::uint32_t>(outline.size());
  for (std::uint32_t i = 0; i < m0; ++i) {
    add(m, outline[i].x(), outline[i].y(), -1, normals[i].x(), normals[i].y(), 0);
    add(m, outline[i].x(), outline[i].y(), 1, normals[i].x(), normals[i].y(), 0);
  }
  for (std::uint32_t i = 0; i < m0; ++i) {
    const std::uint32_t a = 2 * i, b = a + 1, c = 2 * ((i + 1) % m0), d = c + 1;
    tri(m, a, c, d);
    tri(m, a, d, b);
  }
  cap(m, outline, 1.0, true);
  cap(m, outline, -1.0, false);
  return m;
}

}  // namespace loopsim::render

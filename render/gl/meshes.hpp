// Triangle meshes of the unit primitives render/ draws, built on the CPU
// (no GL): each part of a mechanism is one of these under a model matrix.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace loopsim::render {

struct Vertex {
  float p[3];
  float n[3];
};

struct MeshData {
  std::vector<Vertex> vertices;
  std::vector<std::uint32_t> indices;  // triangles, counter-clockwise seen from outside
};

// Radius 1, axis +z from z = 0 to z = 1, closed by flat caps.
MeshData cylinder_mesh(int segments);
// Radius 1 about the origin.
MeshData sphere_mesh(int slices, int stacks);
// The cube [-1, 1]^3.
MeshData box_mesh();
// Base radius 1 at z = 0, apex at z = 1, closed.
MeshData cone_mesh(int segments);
// A convex polygon (counter-clockwise in the xy plane) grown
// outwards by `round` (corners become arcs about the polygon's corners; 0 keeps
// them sharp) and extruded from z = -1 to z = 1.
MeshData prism_mesh(const std::vector<Eigen::Vector2d>& polygon, double round, int corner_segments);

}  // namespace loopsim::render

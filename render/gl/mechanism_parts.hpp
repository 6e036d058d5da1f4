// What the two halves of MechanismView share (mechanism_view.hpp): the joint
// symbols' sizes and a few small geometric helpers (GraphView uses them too). mechanism_view.cpp sizes
// the parts from the description; mechanism_items.cpp lays them out at an
// instant.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace loopsim::render::mechanism_detail {

// Symbol sizes in units of the symbol's reference radius (the thicker of its
// neighbouring links').
constexpr double kPinRadius = 2.2, kPinHalfLength = 2.5;          // revolute: a barrel along the axis
constexpr double kCrossRadius = 1.0, kCrossHalfLength = 2.6;      // universal: two crossed pins ...
constexpr double kHubHalf = 1.3;                                  // ... on a cubic hub
constexpr double kBallRadius = 2.7;                               // spherical: a ball
constexpr double kCollarHalfLength = 1.7, kCollarHalfWidth = 1.5; // prismatic: a square collar
constexpr double kMountHalfWidth = 1.4;                           // base pedestals
constexpr double kRailHalfWidth = 0.7;                            // the rail of a prismatic joint on the base
// A symbol reaches at most this share of its shorter neighbouring link's
// length (its reference radius r at most kSymbolShare / kPinHalfLength of it),
// and of the platform's radius.
constexpr double kSymbolShare = 0.2, kPlatformShare = 0.15;

// The material's colour unless the visual gives one (sRGB; negative: none).
inline Eigen::Vector3f colour_of(const std::optional<Eigen::Vector3d>& c) {
  return c ? Eigen::Vector3f(c->cast<float>()) : Eigen::Vector3f::Constant(-1.0f);
}

inline Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& z) {
  const Eigen::Vector3d t = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return (t - z * z.dot(t)).normalized();
}

inline Eigen::Matrix4f affine(const Eigen::Matrix3d& L, const Eigen::Vector3d& t) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = L;
  M.topRightCorner<3, 1>() = t;
  return M.cast<float>();
}

// The convex hull of points in a plane, counter-clockwise (Andrew's monotone
// chain); points closer than 1e-9 m count once, and fewer than three come
// back as they are.
inline std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  p.erase(std::unique(p.begin(), p.end(), [](const auto& a, const auto& b) { return (a - b).norm() < 1e-9; }), p.end());
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

}  // namespace loopsim::render::mechanism_detail

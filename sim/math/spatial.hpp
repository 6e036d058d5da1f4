// Small spatial-algebra helpers, generic in the scalar type.
//
// Conventions (Featherstone, all in the world frame): a spatial motion vector
// is (w; v_O), with v_O the velocity of the body point at the world origin; a
// spatial force is (n_O; f). Classical quantities at a point o follow from
// v_o = v_O + w x o and a_o = A_lin + A_ang x o + w x v_o.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace loopsim {

// The small helpers below are forced inline: called from every stage of an
// evaluation, out-of-line copies of them cost up to 14% of the shipped
// binary's samples.
#if defined(__GNUC__)
#define LOOPSIM_INLINE inline __attribute__((always_inline))
#else
#define LOOPSIM_INLINE inline
#endif

template <class S> using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S> using Mat3 = Eigen::Matrix<S, 3, 3>;
template <class S> using Vec6 = Eigen::Matrix<S, 6, 1>;
template <class S> using Mat6 = Eigen::Matrix<S, 6, 6>;

template <class S>
LOOPSIM_INLINE Vec3<S> cross(const Vec3<S>& a, const Vec3<S>& b) {
  return Vec3<S>(a.y() * b.z() - a.z() * b.y(), a.z() * b.x() - a.x() * b.z(),
                 a.x() * b.y() - a.y() * b.x());
}

template <class S>
LOOPSIM_INLINE Mat3<S> skew(const Vec3<S>& a) {
  Mat3<S> m;
  m << S(0.0), -a.z(), a.y(), a.z(), S(0.0), -a.x(), -a.y(), a.x(), S(0.0);
  return m;
}

// Rotation about the unit axis a by the angle whose sine and cosine are s, c (Rodrigues).
template <class S>
LOOPSIM_INLINE Mat3<S> axis_rotation(const Eigen::Vector3d& a, const S& s, const S& c) {
  const S v = S(1.0) - c;
  Mat3<S> R;
  R(0, 0) = c + v * a.x() * a.x();
  R(1, 1) = c + v * a.y() * a.y();
  R(2, 2) = c + v * a.z() * a.z();
  R(0, 1) = v * a.x() * a.y() - s * a.z();
  R(1, 0) = v * a.x() * a.y() + s * a.z();
  R(0, 2) = v * a.x() * a.z() + s * a.y();
  R(2, 0) = v * a.x() * a.z() - s * a.y();
  R(1, 2) = v * a.y() * a.z() - s * a.x();
  R(2, 1) = v * a.y() * a.z() + s * a.x();
  return R;
}

// Orientation error vex(skew(E)) with E = R_a R_b^T: zero when R_a = R_b, and
// its rate there is w_a - w_b (world frame).
template <class S>
LOOPSIM_INLINE Vec3<S> rotation_error(const Mat3<S>& Ra, const Mat3<S>& Rb) {
  const Mat3<S> E = Ra * Rb.transpose();
  return Vec3<S>(S(0.5) * (E(2, 1) - E(1, 2)), S(0.5) * (E(0, 2) - E(2, 0)),
                 S(0.5) * (E(1, 0) - E(0, 1)));
}

// Spatial motion cross product (w1; v1) x (w2; v2).
template <class S>
LOOPSIM_INLINE Vec6<S> motion_cross(const Vec6<S>& a, const Vec6<S>& b) {
  Vec6<S> r;
  const Vec3<S> w1 = a.template head<3>(), v1 = a.template tail<3>();
  const Vec3<S> w2 = b.template head<3>(), v2 = b.template tail<3>();
  r.template head<3>() = cross(w1, w2);
  r.template tail<3>() = cross(w1, v2) + cross(v1, w2);
  return r;
}

// Spatial force cross product (w; v) x* (n; f).
template <class S>
LOOPSIM_INLINE Vec6<S> force_cross(const Vec6<S>& a, const Vec6<S>& f) {
  Vec6<S> r;
  const Vec3<S> w = a.template head<3>(), v = a.template tail<3>();
  const Vec3<S> n = f.template head<3>(), ff = f.template tail<3>();
  r.template head<3>() = cross(w, n) + cross(v, ff);
  r.template tail<3>() = cross(w, ff);
  return r;
}

// Rigid-body inertia about the world origin in compact form: mass m, first
// moment h = m c, rotational inertia I_O about the origin (world frame).
template <class S>
struct SpatialInertiaT {
  S m = S(0.0);
  Vec3<S> h = Vec3<S>::Zero();
  Mat3<S> I = Mat3<S>::Zero();

  LOOPSIM_INLINE static SpatialInertiaT from_body(const S& mass, const Vec3<S>& c, const Mat3<S>& Ic_world) {
    SpatialInertiaT s;
    s.m = mass;
    s.h = mass * c;
    // I_O = Ic + m (|c|^2 1 - c c^T), symmetric: 6 entries
    const S mcc = mass * c.squaredNorm();
    for (int i = 0; i < 3; ++i) {
      s.I(i, i) = Ic_world(i, i) + (mcc - s.h[i] * c[i]);
      for (int k = 0; k < i; ++k) s.I(i, k) = s.I(k, i) = Ic_world(i, k) - s.h[i] * c[k];
    }
    return s;
  }
  LOOPSIM_INLINE SpatialInertiaT& operator+=(const SpatialInertiaT& o) { m += o.m; h += o.h; I += o.I; return *this; }
  // Momentum of a motion (w; v_O): (I w + h x v; m v - h x w).
  LOOPSIM_INLINE Vec6<S> operator*(const Vec6<S>& V) const {
    const Vec3<S> w = V.template head<3>(), v = V.template tail<3>();
    Vec6<S> f;
    f.template head<3>() = I * w + cross<S>(h, v);
    f.template tail<3>() = m * v - cross<S>(h, w);
    return f;
  }
};
using SpatialInertia = SpatialInertiaT<double>;

}  // namespace loopsim

// Inverse of a chain Jacobian [rG_u^phi] = [rG_phi^u]^-1 (paper eq 34).
//
// A chain that ends in a spherical joint (ChainModel::wrist >= 0: three
// revolutes whose axes meet at the point p_c) has a Jacobian with block
// structure. With u_dot = (v_o, w) at the platform origin o and d = o - p_c,
// a wrist column is (w_j x d; w_j) = (-[d]x w_j; w_j), so the row operation
// T = [1 [d]x; 0 1] (the twist moved to p_c) zeroes the wrist's linear rows:
//   T J = [P 0; C_o C_s] in the columns (other joints o, wrist s), with
//   P = A_o + [d]x C_o  (A_o, C_o: linear and angular rows of the o columns).
// Hence, with Q = P^-1 and W = C_s^-1 (3 x 3, by cofactors, no pivoting):
//   rows o of J^-1:  [Q, Q [d]x]
//   rows s of J^-1:  [-K Q, W - K Q [d]x],  K = W C_o.
// 177 mults, 115 adds and 2 divisions (bench --op-counts) against 210 / 150 / 6 for the 6 x 6
// Gauss-Jordan inverse, and no pivot search. Every other chain, and the
// tests that compare both, use SmallLU::invert.
//
// Both return the exact reciprocal 1-norm condition number of the Jacobian,
// 1 / (|J|_1 |J^-1|_1), and 0 when it is singular (one per lane for the
// chains of a chain pack).
#pragma once

#include "sim/algorithm/chain_kinematics.hpp"
#include "sim/math/small_lu.hpp"

namespace loopsim {

namespace detail {
// The conditioning arithmetic, in double for every scalar type but the lanes
// of a chain pack (chain_pack.hpp), which overload these by argument-dependent
// lookup and get one estimate per lane.
inline double abs_value(double x) { return std::abs(x); }
template <class S> double abs_value(const S& x) { return std::abs(static_cast<double>(x)); }
inline double max_value(double a, double b) { return a > b ? a : b; }
// a determinant an inverse can divide by: nonzero and finite
inline bool det_usable(double det) { return std::abs(det) > 0.0 && det - det == 0.0; }
template <class S> bool det_usable(const S& det) { return det_usable(static_cast<double>(det)); }
// 1 / (|A|_1 |A^-1|_1) where usable, else (singular, or NaN) 0
inline double reciprocal_condition(double norm_a, double norm_inv, bool usable) {
  const double r = 1.0 / (norm_a * norm_inv);
  return usable && r == r ? r : 0.0;
}

template <class S, int n>
auto norm1(const Eigen::Matrix<S, n, n>& A) {
  decltype(abs_value(A(0, 0))) worst = 0.0;
  for (int j = 0; j < n; ++j) {
    decltype(abs_value(A(0, 0))) c = 0.0;
    for (int i = 0; i < n; ++i) c += abs_value(A(i, j));
    worst = max_value(c, worst);
  }
  return worst;
}

// inv = A^-1 by cofactors: row i of the inverse is (col i+1 x col i+2) / det.
// 30 mults, 11 adds, 1 division. Returns det: inv is meaningful only where
// det_usable(det).
template <class S>
LOOPSIM_INLINE S invert3(const Mat3<S>& A, Mat3<S>& inv) {
  const Vec3<S> a = A.col(0), b = A.col(1), c = A.col(2);
  const Vec3<S> r0 = cross<S>(b, c), r1 = cross<S>(c, a), r2 = cross<S>(a, b);
  const S det = a.x() * r0.x() + a.y() * r0.y() + a.z() * r0.z();
  const S s = S(1.0) / det;
  inv.row(0) = (r0 * s).transpose();
  inv.row(1) = (r1 * s).transpose();
  inv.row(2) = (r2 * s).transpose();
  return det;
}
}  // namespace detail

// Block inverse of a Jacobian whose columns w..w+2 are a spherical joint's,
// centred at p_c, the task point o (see above). Returns the reciprocal 1-norm
// condition number (0 when singular).
template <class S>
auto wrist_block_invert(const Eigen::Matrix<S, 6, 6>& J, int w, const Vec3<S>& d, Eigen::Matrix<S, 6, 6>& inv) {
  using detail::det_usable;
  int o[3], n_o = 0;
  for (int j = 0; j < 6; ++j)
    if (j < w || j > w + 2) o[n_o++] = j;
  Mat3<S> P, Co, Cs, Q, W;
  for (int i = 0; i < 3; ++i) {
    const Vec3<S> a = J.template block<3, 1>(0, o[i]);
    Co.col(i) = J.template block<3, 1>(3, o[i]);
    P.col(i) = a + cross<S>(d, Vec3<S>(Co.col(i)));
    Cs.col(i) = J.template block<3, 1>(3, w + i);
  }
  const S det_P = detail::invert3<S>(P, Q), det_C = detail::invert3<S>(Cs, W);
  Mat3<S> E;  // Q [d]x: row i is (row i of Q) x d
  for (int i = 0; i < 3; ++i) E.row(i) = cross<S>(Vec3<S>(Q.row(i).transpose()), d).transpose();
  const Mat3<S> K = W.lazyProduct(Co);
  const Mat3<S> KQ = K.lazyProduct(Q);
  Mat3<S> WKE = W;
  WKE.noalias() -= K.lazyProduct(E);
  for (int i = 0; i < 3; ++i) {
    inv.template block<1, 3>(o[i], 0) = Q.row(i);
    inv.template block<1, 3>(o[i], 3) = E.row(i);
    inv.template block<1, 3>(w + i, 0) = -KQ.row(i);
    inv.template block<1, 3>(w + i, 3) = WKE.row(i);
  }
  using detail::reciprocal_condition;  // unqualified: the lanes' overloads by argument-dependent lookup
  return reciprocal_condition(detail::norm1<S, 6>(J), detail::norm1<S, 6>(inv), det_usable(det_P) & det_usable(det_C));
}

// inv = A^-1 for the small inversions of ICTM: a 3 x 3 by cofactors (30
// mults against Gauss-Jordan's 24 but no pivot search, row swaps or
// dependent divisions: 4x faster), larger ones by SmallLU's Gauss-Jordan.
// Returns the exact reciprocal 1-norm condition number, 0 when singular.
template <class S, int n>
auto small_inverse(const Eigen::Matrix<S, n, n>& A, Eigen::Matrix<S, n, n>& inv) {
  if constexpr (n == 3) {
    const S det = detail::invert3<S>(A, inv);
    using detail::det_usable;
    using detail::reciprocal_condition;
    return reciprocal_condition(detail::norm1<S, 3>(A), detail::norm1<S, 3>(inv), det_usable(det));
  } else {
    return SmallLU<S, n>::invert(A, inv);
  }
}

// [rG_u^phi] of chain c at its frames f: by blocks when the chain ends in a
// spherical joint, else by small_inverse. Returns the reciprocal 1-norm
// condition number (0 when singular). Chain: ChainModel<N> or a chain pack's.
template <class S, int N, class Chain>
auto chain_jacobian_inverse(const Chain& c, const ChainFrames<S, N>& f, const Eigen::Matrix<S, N, N>& J,
                            Eigen::Matrix<S, N, N>& inv) {
  if constexpr (N == 6) {
    if (c.wrist >= 0) return wrist_block_invert<S>(J, c.wrist, Vec3<S>(f.o_P - f.p[c.wrist]), inv);
  }
  return small_inverse<S, N>(J, inv);
}

}  // namespace loopsim

// A scalar of W doubles, one per chain, each operation done on all of them at
// once (the GCC/Clang vector extension): the chains of a mechanism run through
// the same generic code side by side (chain_pack_kernels.hpp). Every lane does
// the double code's IEEE operations (the units that use it are built without
// FMA contraction); only where Eigen sums a product for a custom scalar in
// another association than for double do the results differ, by rounding.
//
// Only for the per-ISA translation units (chain_pack_*.cpp): this header puts
// Lanes in an unnamed namespace, so each of them has its own type and every
// template instantiated with it stays local to that unit's instruction set.
#pragma once

#include <Eigen/Core>

#include "sim/math/spatial.hpp"

namespace loopsim {
namespace {

template <int W> struct LaneVector;
template <> struct LaneVector<4> { typedef double type __attribute__((vector_size(32))); };
template <> struct LaneVector<8> { typedef double type __attribute__((vector_size(64))); };

template <int W>
struct Lanes {
  using V = typename LaneVector<W>::type;
  using Mask = decltype(V{} > V{});  // all ones where true, per lane
  V v;

  Lanes() = default;
  LOOPSIM_INLINE Lanes(double x) {  // NOLINT: implicit from constants, as double is
    for (int i = 0; i < W; ++i) v[i] = x;
  }
  LOOPSIM_INLINE explicit Lanes(V x) : v(x) {}
  LOOPSIM_INLINE double operator[](int i) const { return v[i]; }
  LOOPSIM_INLINE void set(int i, double x) { v[i] = x; }
  // W doubles from memory (one unaligned load) and back
  LOOPSIM_INLINE static Lanes load(const double* p) {
    Lanes x;
    __builtin_memcpy(&x.v, p, sizeof x.v);
    return x;
  }
  LOOPSIM_INLINE void store(double* p) const { __builtin_memcpy(p, &v, sizeof v); }
  // x in lane i, the others kept (a blend in registers, where set() with a
  // lane known only at run time goes through memory)
  LOOPSIM_INLINE Lanes with(int i, double x) const {
    using I = decltype(V{} > V{});
    I lane;
    for (int l = 0; l < W; ++l) lane[l] = l;
    return Lanes((lane == static_cast<long long>(i)) ? (V{} + x) : v);
  }

  LOOPSIM_INLINE friend Lanes operator+(Lanes a, Lanes b) { return Lanes(a.v + b.v); }
  LOOPSIM_INLINE friend Lanes operator-(Lanes a, Lanes b) { return Lanes(a.v - b.v); }
  LOOPSIM_INLINE friend Lanes operator*(Lanes a, Lanes b) { return Lanes(a.v * b.v); }
  LOOPSIM_INLINE friend Lanes operator/(Lanes a, Lanes b) { return Lanes(a.v / b.v); }
  LOOPSIM_INLINE Lanes operator-() const { return Lanes(-v); }
  LOOPSIM_INLINE Lanes& operator+=(Lanes b) { v += b.v; return *this; }
  LOOPSIM_INLINE Lanes& operator-=(Lanes b) { v -= b.v; return *this; }
  LOOPSIM_INLINE Lanes& operator*=(Lanes b) { v *= b.v; return *this; }
  LOOPSIM_INLINE Lanes& operator/=(Lanes b) { v /= b.v; return *this; }
};

// The conditioning arithmetic of chain_inverse.hpp, lane by lane (found by
// argument-dependent lookup): the same comparisons the double versions make.
template <int W>
LOOPSIM_INLINE Lanes<W> abs_value(const Lanes<W>& x) {
  Lanes<W> r;
  for (int i = 0; i < W; ++i) r.v[i] = __builtin_fabs(x.v[i]);
  return r;
}
template <int W>
LOOPSIM_INLINE Lanes<W> max_value(const Lanes<W>& a, const Lanes<W>& b) {
  return Lanes<W>(a.v > b.v ? a.v : b.v);
}
template <int W>
LOOPSIM_INLINE typename Lanes<W>::Mask det_usable(const Lanes<W>& det) {
  return (abs_value(det).v > 0.0) & ((det.v - det.v) == 0.0);
}
template <int W>
LOOPSIM_INLINE Lanes<W> reciprocal_condition(const Lanes<W>& norm_a, const Lanes<W>& norm_inv,
                                             typename Lanes<W>::Mask usable) {
  using V = typename Lanes<W>::V;
  const V r = 1.0 / (norm_a.v * norm_inv.v);
  return Lanes<W>((usable & (r == r)) ? r : V{});
}

}  // namespace
}  // namespace loopsim

namespace Eigen {
template <int W>
struct NumTraits<loopsim::Lanes<W>> : NumTraits<double> {
  using Real = loopsim::Lanes<W>;
  using NonInteger = loopsim::Lanes<W>;
  using Nested = loopsim::Lanes<W>;
  using Literal = loopsim::Lanes<W>;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 0, ReadCost = 1, AddCost = 1,
         MulCost = 1 };
};
template <int W, typename BinaryOp>
struct ScalarBinaryOpTraits<loopsim::Lanes<W>, double, BinaryOp> { using ReturnType = loopsim::Lanes<W>; };
template <int W, typename BinaryOp>
struct ScalarBinaryOpTraits<double, loopsim::Lanes<W>, BinaryOp> { using ReturnType = loopsim::Lanes<W>; };
}  // namespace Eigen

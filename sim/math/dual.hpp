// Forward-mode dual numbers for exact derivatives (PCDM, paper section 3.1).
//
// Dual<T> carries a value and one directional derivative. Nesting
// Dual<Dual<double>> with both parts seeded by the same direction v gives the
// second directional derivative v^T (d^2 f) v in the innermost epsilon part,
// which is exactly the term (d/dt f_phi) phi_dot of eq 20. No finite
// differences are taken anywhere.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <type_traits>

namespace loopsim {

template <class T>
struct Dual {
  T v{};  // value
  T d{};  // derivative along the seeded direction

  Dual() = default;
  // A constant (derivative 0) from anything the value type takes: double,
  // the inner dual of a nested one, or the counting scalar (op_count.hpp).
  template <class U, std::enable_if_t<std::is_convertible_v<const U&, T> && !std::is_same_v<U, Dual>, int> = 0>
  Dual(const U& value) : v(value), d(0.0) {}  // NOLINT: implicit from constants
  Dual(const T& value, const T& deriv) : v(value), d(deriv) {}

  Dual& operator+=(const Dual& o) { v += o.v; d += o.d; return *this; }
  Dual& operator-=(const Dual& o) { v -= o.v; d -= o.d; return *this; }
  Dual& operator*=(const Dual& o) { d = d * o.v + v * o.d; v *= o.v; return *this; }
  Dual& operator/=(const Dual& o) { *this = *this / o; return *this; }
  Dual operator-() const { return Dual(-v, -d); }

  friend Dual operator+(Dual a, const Dual& b) { return a += b; }
  friend Dual operator-(Dual a, const Dual& b) { return a -= b; }
  friend Dual operator*(const Dual& a, const Dual& b) { return Dual(a.v * b.v, a.d * b.v + a.v * b.d); }
  friend Dual operator/(const Dual& a, const Dual& b) {
    T inv = T(1.0) / b.v;
    return Dual(a.v * inv, (a.d * b.v - a.v * b.d) * inv * inv);
  }
  friend bool operator<(const Dual& a, const Dual& b) { return a.v < b.v; }
  friend bool operator>(const Dual& a, const Dual& b) { return a.v > b.v; }
  friend bool operator<=(const Dual& a, const Dual& b) { return a.v <= b.v; }
  friend bool operator>=(const Dual& a, const Dual& b) { return a.v >= b.v; }
  friend bool operator==(const Dual& a, const Dual& b) { return a.v == b.v; }
  friend bool operator!=(const Dual& a, const Dual& b) { return a.v != b.v; }
};

template <class T> Dual<T> sin(const Dual<T>& x) { using std::sin; using std::cos; return Dual<T>(sin(x.v), cos(x.v) * x.d); }
template <class T> Dual<T> cos(const Dual<T>& x) { using std::sin; using std::cos; return Dual<T>(cos(x.v), -sin(x.v) * x.d); }
template <class T> Dual<T> sqrt(const Dual<T>& x) {
  using std::sqrt;
  T s = sqrt(x.v);
  return Dual<T>(s, x.d / (T(2.0) * s));
}
template <class T> Dual<T> abs(const Dual<T>& x) { return x.v < T(0.0) ? -x : x; }

// The value part at any nesting depth.
inline double value_of(double x) { return x; }
template <class T> double value_of(const Dual<T>& x) { return value_of(x.v); }

}  // namespace loopsim

namespace Eigen {
template <class T>
struct NumTraits<loopsim::Dual<T>> : NumTraits<double> {
  using Real = loopsim::Dual<T>;
  using NonInteger = loopsim::Dual<T>;
  using Nested = loopsim::Dual<T>;
  using Literal = loopsim::Dual<T>;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1,
         ReadCost = 2 * NumTraits<T>::ReadCost, AddCost = 2 * NumTraits<T>::AddCost,
         MulCost = 3 * NumTraits<T>::MulCost };
};
template <class T, typename BinaryOp>
struct ScalarBinaryOpTraits<loopsim::Dual<T>, double, BinaryOp> { using ReturnType = loopsim::Dual<T>; };
template <class T, typename BinaryOp>
struct ScalarBinaryOpTraits<double, loopsim::Dual<T>, BinaryOp> { using ReturnType = loopsim::Dual<T>; };
}  // namespace Eigen

// A counting scalar for the paper's operation counts (Tables 1 and 2).
//
// Counted wraps a double and counts, in thread-local counters, every
// floating-point operation executed on it: additions and subtractions (add),
// multiplications (mul), divisions (div), square roots (sqrt) and sines and
// cosines (trig). Negation, copies, comparisons and conversions are free (the
// paper counts neither sign changes nor data movement). Comparisons are by
// value, so pivoting and branching take exactly the path the double code takes.
//
// Run the same templated kinematics and loop-constraint code that the
// simulation uses (Data<N, Counted>, hocm/ictm, SmallLU, chain_*) and read the
// counters with OpScope.
#pragma once

#include <cmath>
#include <ostream>

#include <Eigen/Core>

namespace loopsim {

struct OpCounts {
  long add = 0, mul = 0, div = 0, sqrt = 0, trig = 0;
  OpCounts& operator+=(const OpCounts& o) {
    add += o.add; mul += o.mul; div += o.div; sqrt += o.sqrt; trig += o.trig;
    return *this;
  }
  friend OpCounts operator-(OpCounts a, const OpCounts& b) {
    a.add -= b.add; a.mul -= b.mul; a.div -= b.div; a.sqrt -= b.sqrt; a.trig -= b.trig;
    return a;
  }
  friend OpCounts operator+(OpCounts a, const OpCounts& b) { return a += b; }
  friend bool operator==(const OpCounts& a, const OpCounts& b) {
    return a.add == b.add && a.mul == b.mul && a.div == b.div && a.sqrt == b.sqrt && a.trig == b.trig;
  }
};

inline OpCounts& op_counts() {
  static thread_local OpCounts c;
  return c;
}

// Counts of this thread since construction (or the last reset()).
class OpScope {
 public:
  OpScope() : start_(op_counts()) {}
  OpCounts counts() const { return op_counts() - start_; }
  void reset() { start_ = op_counts(); }

 private:
  OpCounts start_;
};

class Counted {
 public:
  Counted() = default;
  Counted(double v) : v_(v) {}  // NOLINT: implicit from constants, like a double
  explicit operator double() const { return v_; }
  double value() const { return v_; }

  Counted& operator+=(const Counted& o) { ++op_counts().add; v_ += o.v_; return *this; }
  Counted& operator-=(const Counted& o) { ++op_counts().add; v_ -= o.v_; return *this; }
  Counted& operator*=(const Counted& o) { ++op_counts().mul; v_ *= o.v_; return *this; }
  Counted& operator/=(const Counted& o) { ++op_counts().div; v_ /= o.v_; return *this; }
  Counted operator-() const { return Counted(-v_); }
  Counted operator+() const { return *this; }

  friend Counted operator+(Counted a, const Counted& b) { return a += b; }
  friend Counted operator-(Counted a, const Counted& b) { return a -= b; }
  friend Counted operator*(Counted a, const Counted& b) { return a *= b; }
  friend Counted operator/(Counted a, const Counted& b) { return a /= b; }

  friend bool operator<(const Counted& a, const Counted& b) { return a.v_ < b.v_; }
  friend bool operator>(const Counted& a, const Counted& b) { return a.v_ > b.v_; }
  friend bool operator<=(const Counted& a, const Counted& b) { return a.v_ <= b.v_; }
  friend bool operator>=(const Counted& a, const Counted& b) { return a.v_ >= b.v_; }
  friend bool operator==(const Counted& a, const Counted& b) { return a.v_ == b.v_; }
  friend bool operator!=(const Counted& a, const Counted& b) { return a.v_ != b.v_; }
  friend std::ostream& operator<<(std::ostream& os, const Counted& a) { return os << a.v_; }

 private:
  double v_ = 0.0;
};

inline Counted sqrt(const Counted& x) { ++op_counts().sqrt; return Counted(std::sqrt(x.value())); }
inline Counted sin(const Counted& x) { ++op_counts().trig; return Counted(std::sin(x.value())); }
inline Counted cos(const Counted& x) { ++op_counts().trig; return Counted(std::cos(x.value())); }
inline Counted abs(const Counted& x) { return Counted(std::abs(x.value())); }
inline Counted atan2(const Counted& y, const Counted& x) {
  ++op_counts().trig;
  return Counted(std::atan2(y.value(), x.value()));
}
inline Counted acos(const Counted& x) { ++op_counts().trig; return Counted(std::acos(x.value())); }
inline double value_of(const Counted& x) { return x.value(); }

}  // namespace loopsim

namespace Eigen {
template <>
struct NumTraits<loopsim::Counted> : NumTraits<double> {
  using Real = loopsim::Counted;
  using NonInteger = loopsim::Counted;
  using Nested = loopsim::Counted;
  using Literal = loopsim::Counted;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1,
         ReadCost = 1, AddCost = 1, MulCost = 1 };
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<loopsim::Counted, double, BinaryOp> { using ReturnType = loopsim::Counted; };
template <typename BinaryOp>
struct ScalarBinaryOpTraits<double, loopsim::Counted, BinaryOp> { using ReturnType = loopsim::Counted; };
}  // namespace Eigen

// LU factorization with partial pivoting for small fixed-size matrices
// (the N x N chain Jacobians, [G_u^a], and HOCM's N_p x N_p [A]).
//
// Written out instead of Eigen::PartialPivLU, whose blocked algorithm and
// triangular-solve kernels dominate the cost at these sizes. Generic in the
// scalar type, so the operation counts run through it too. rcond() is the
// reciprocal 1-norm condition number estimated by Hager's method (a few
// solves with the factors); inverse_rcond() is exact given the inverse.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

#include <Eigen/Core>

namespace loopsim {

template <class S, int n>
class SmallLU {
 public:
  using Mat = Eigen::Matrix<S, n, n>;

  void compute(const Mat& A) {
    lu_ = A;
    norm1_ = 0.0;
    for (int j = 0; j < n; ++j) {
      double c = 0.0;
      for (int i = 0; i < n; ++i) c += std::abs(value(A(i, j)));
      if (c > norm1_) norm1_ = c;
    }
    singular_ = false;
    for (int k = 0; k < n; ++k) {
      int p = k;
      double best = std::abs(value(lu_(k, k)));
      for (int i = k + 1; i < n; ++i) {
        const double a = std::abs(value(lu_(i, k)));
        if (a > best) { best = a; p = i; }
      }
      perm_[k] = p;
      if (p != k) lu_.row(k).swap(lu_.row(p));
      if (!(best > 0.0)) { singular_ = true; continue; }
      const S inv = S(1.0) / lu_(k, k);
      for (int i = k + 1; i < n; ++i) lu_(i, k) *= inv;
      for (int j = k + 1; j < n; ++j) {
        const S u = lu_(k, j);
        S* col = &lu_(0, j);
        const S* l = &lu_(0, k);
        for (int i = k + 1; i < n; ++i) col[i] -= l[i] * u;
      }
    }
  }

  // B <- A^-1 B
  template <int m>
  void solve_in_place(Eigen::Matrix<S, n, m>& B) const {
    for (int k = 0; k < n; ++k)
      if (perm_[k] != k) B.row(k).swap(B.row(perm_[k]));
    for (int c = 0; c < B.cols(); ++c) {
      S* b = &B(0, c);
      for (int k = 0; k < n; ++k) {  // L y = b (unit diagonal)
        const S bk = b[k];
        const S* l = &lu_(0, k);
        for (int i = k + 1; i < n; ++i) b[i] -= l[i] * bk;
      }
      for (int k = n - 1; k >= 0; --k) {  // U x = y
        b[k] /= lu_(k, k);
        const S bk = b[k];
        const S* u = &lu_(0, k);
        for (int i = 0; i < k; ++i) b[i] -= u[i] * bk;
      }
    }
  }

  template <int m>
  Eigen::Matrix<S, n, m> solve(const Eigen::Matrix<S, n, m>& B) const {
    Eigen::Matrix<S, n, m> X = B;
    solve_in_place(X);
    return X;
  }

  Mat inverse() const {
    Mat X = Mat::Identity();
    solve_in_place(X);
    return X;
  }

  bool singular() const { return singular_; }

  // Inverse by in-place Gauss-Jordan elimination with partial pivoting. Per
  // pivot: the pivot row scaled (n - 1 mults), every other row updated off
  // the pivot column (n - 1 mults and adds) and its pivot-column entry
  // replaced (1 mult): n^3 - n mults, n (n - 1)^2 adds and n divisions in all,
  // no operation on a known 0 or 1. Returns the exact reciprocal 1-norm
  // condition number, 0 when singular.
  static double invert(const Mat& A, Mat& inv) {
    // In place on row-major storage: row interchanges are recorded and undone
    // as column interchanges at the end.
    Eigen::Matrix<S, n, n, Eigen::RowMajor> a = A;
    std::array<int, n> piv;
    double norm1 = 0.0;
    for (int j = 0; j < n; ++j) {
      double c = 0.0;
      for (int i = 0; i < n; ++i) c += std::abs(value(A(i, j)));
      if (c > norm1) norm1 = c;
    }
    for (int k = 0; k < n; ++k) {
      int p = k;
      double best = std::abs(value(a(k, k)));
      for (int i = k + 1; i < n; ++i) {
        const double v = std::abs(value(a(i, k)));
        if (v > best) { best = v; p = i; }
      }
      if (!(best > 0.0)) return 0.0;
      piv[k] = p;
      if (p != k) a.row(k).swap(a.row(p));
      const S inv_pivot = S(1.0) / a(k, k);
      if constexpr (std::is_same_v<S, double>) {
        // whole rows, in vector registers: the pivot column set to 1 (pivot
        // row) or 0 (other rows) first gives the very same values as the
        // counted path below, which skips those known entries
        a(k, k) = 1.0;
        a.row(k) *= inv_pivot;
        for (int i = 0; i < n; ++i) {
          if (i == k) continue;
          const double f = a(i, k);
          a(i, k) = 0.0;
          a.row(i) -= f * a.row(k);
        }
      } else {
        // columns before and after k in two loops: no branch in the inner loop
        for (int j = 0; j < k; ++j) a(k, j) *= inv_pivot;
        for (int j = k + 1; j < n; ++j) a(k, j) *= inv_pivot;
        a(k, k) = inv_pivot;
        for (int i = 0; i < n; ++i) {
          if (i == k) continue;
          const S f = a(i, k);
          for (int j = 0; j < k; ++j) a(i, j) -= f * a(k, j);
          for (int j = k + 1; j < n; ++j) a(i, j) -= f * a(k, j);
          a(i, k) = -(f * inv_pivot);
        }
      }
    }
    for (int k = n - 1; k >= 0; --k)
      if (piv[k] != k) a.col(k).swap(a.col(piv[k]));
    inv = a;
    double ni = 0.0;
    for (int j = 0; j < n; ++j) {
      double c = 0.0;
      for (int i = 0; i < n; ++i) c += std::abs(value(inv(i, j)));
      if (c > ni) ni = c;
    }
    const double r = 1.0 / (norm1 * ni);
    return r == r ? r : 0.0;
  }
  double norm1() const { return norm1_; }

  // Exact reciprocal 1-norm condition number from the inverse of this matrix.
  double inverse_rcond(const Mat& inv) const {
    if (singular_) return 0.0;
    double ni = 0.0;
    for (int j = 0; j < n; ++j) {
      double c = 0.0;
      for (int i = 0; i < n; ++i) c += std::abs(value(inv(i, j)));
      if (c > ni) ni = c;
    }
    const double r = 1.0 / (norm1_ * ni);
    return r == r ? r : 0.0;
  }

  // Hager's estimate of the reciprocal 1-norm condition number.
  double rcond() const {
    if (singular_ || !(norm1_ > 0.0)) return 0.0;
    Eigen::Matrix<double, n, 1> x = Eigen::Matrix<double, n, 1>::Constant(1.0 / n), y, z;
    double est = 0.0;
    for (int it = 0; it < 5; ++it) {
      y = x;
      solve_value(y, false);
      est = y.template lpNorm<1>();
      for (int i = 0; i < n; ++i) z[i] = y[i] >= 0 ? 1.0 : -1.0;
      solve_value(z, true);
      int j;
      const double zmax = z.cwiseAbs().maxCoeff(&j);
      if (it > 0 && zmax <= z.dot(x)) break;
      x.setZero();
      x[j] = 1.0;
    }
    const double r = 1.0 / (norm1_ * est);
    return r == r ? r : 0.0;
  }

 private:
  static double value(double x) { return x; }
  template <class T> static double value(const T& x) { return static_cast<double>(x); }

  // Solve with A (transpose = false) or A^T in double precision on the values.
  void solve_value(Eigen::Matrix<double, n, 1>& b, bool transpose) const {
    if (!transpose) {
      for (int k = 0; k < n; ++k)
        if (perm_[k] != k) std::swap(b[k], b[perm_[k]]);
      for (int k = 0; k < n; ++k)
        for (int i = k + 1; i < n; ++i) b[i] -= value(lu_(i, k)) * b[k];
      for (int k = n - 1; k >= 0; --k) {
        b[k] /= value(lu_(k, k));
        for (int i = 0; i < k; ++i) b[i] -= value(lu_(i, k)) * b[k];
      }
    } else {  // A^T = U^T L^T P
      for (int k = 0; k < n; ++k) {
        for (int i = 0; i < k; ++i) b[k] -= value(lu_(i, k)) * b[i];
        b[k] /= value(lu_(k, k));
      }
      for (int k = n - 1; k >= 0; --k)
        for (int i = k + 1; i < n; ++i) b[k] -= value(lu_(i, k)) * b[i];
      for (int k = n - 1; k >= 0; --k)
        if (perm_[k] != k) std::swap(b[k], b[perm_[k]]);
    }
  }

  Mat lu_;
  std::array<int, n> perm_{};
  double norm1_ = 0.0;
  bool singular_ = false;
};

// x = A^-1 b for a symmetric positive definite A (the closed-chain [I_aa]) by
// Cholesky, A = L L^T, written out for the same reason as SmallLU: Eigen's
// LLT and its triangular solves cost twice this at N = 3 and 6. Only the
// lower triangle of A is read. Not positive definite: NaN in x.
template <int n>
void cholesky_solve(const Eigen::Matrix<double, n, n>& A, const Eigen::Matrix<double, n, 1>& b,
                    Eigen::Matrix<double, n, 1>& x) {
  Eigen::Matrix<double, n, n> L;
  Eigen::Matrix<double, n, 1> inv_diag;
  for (int j = 0; j < n; ++j) {
    double s = A(j, j);
    for (int k = 0; k < j; ++k) s -= L(j, k) * L(j, k);
    const double l = s > 0.0 ? std::sqrt(s) : std::numeric_limits<double>::quiet_NaN();
    inv_diag[j] = 1.0 / l;
    for (int i = j + 1; i < n; ++i) {
      double t = A(i, j);
      for (int k = 0; k < j; ++k) t -= L(i, k) * L(j, k);
      L(i, j) = t * inv_diag[j];
    }
  }
  for (int i = 0; i < n; ++i) {  // L y = b
    double t = b[i];
    for (int k = 0; k < i; ++k) t -= L(i, k) * x[k];
    x[i] = t * inv_diag[i];
  }
  for (int i = n - 1; i >= 0; --i) {  // L^T x = y
    double t = x[i];
    for (int k = i + 1; k < n; ++k) t -= L(k, i) * x[k];
    x[i] = t * inv_diag[i];
  }
}

}  // namespace loopsim

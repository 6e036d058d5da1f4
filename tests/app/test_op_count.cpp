// The counting scalar (sim/math/op_count.hpp) and the operation counts of the
// loop-constraint methods (the paper's Tables 1 and 2; app/bench/bench_opcount.hpp).
#include <gtest/gtest.h>

#include <Eigen/Core>

#include "app/bench/bench_opcount.hpp"
#include "sim/math/op_count.hpp"
#include "sim/math/small_lu.hpp"

namespace loopsim {
namespace {

TEST(OpCount, CountsScalarOperationsExactly) {
  const Counted a = 2.0, b = 3.0, c = 4.0, d = 8.0;
  OpScope s;
  const Counted r = (a + b) * c - d / a;  // 1 add, 1 mul, 1 sub, 1 div
  const Counted q = sqrt(r) + sin(a) * cos(b);  // 1 sqrt, 2 trig, 1 mul, 1 add
  const Counted n = -q;  // negation is free
  const OpCounts k = s.counts();
  EXPECT_EQ(k.add, 3);
  EXPECT_EQ(k.mul, 2);
  EXPECT_EQ(k.div, 1);
  EXPECT_EQ(k.sqrt, 1);
  EXPECT_EQ(k.trig, 2);
  EXPECT_DOUBLE_EQ(static_cast<double>(r), 16.0);
  EXPECT_LT(n, Counted(0.0));  // comparisons by value
}

TEST(OpCount, CountsEigenProductsExactly) {
  Eigen::Matrix<Counted, 3, 3> M;
  Eigen::Matrix<Counted, 3, 1> v;
  for (int i = 0; i < 3; ++i) {
    v[i] = i + 1.0;
    for (int j = 0; j < 3; ++j) M(i, j) = 1.0 + i - j;
  }
  OpScope s;
  const Eigen::Matrix<Counted, 3, 1> w = M.lazyProduct(v);  // 3 inner products of length 3
  const OpCounts k = s.counts();
  EXPECT_EQ(k.mul, 9);
  EXPECT_EQ(k.add, 6);
  EXPECT_EQ(k.div, 0);
  EXPECT_DOUBLE_EQ(static_cast<double>(w[0]), 1.0 * 1 + 0.0 * 2 + -1.0 * 3);
}

TEST(OpCount, GaussJordanInversionCount) {
  // SmallLU::invert, in place: per pivot 1 division, n - 1 scalings of the
  // pivot row, n - 1 multiply-subtracts and one multiplication on each of the
  // other n - 1 rows: n^3 - n mults, n (n - 1)^2 adds.
  constexpr int n = 3;
  Eigen::Matrix<Counted, n, n> A, inv;
  A << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  OpScope s;
  const double rc = SmallLU<Counted, n>::invert(A, inv);
  const OpCounts k = s.counts();
  EXPECT_GT(rc, 0.0);
  EXPECT_EQ(k.div, n);
  EXPECT_EQ(k.mul, n * n * n - n);
  EXPECT_EQ(k.add, n * (n - 1) * (n - 1));
  // the inverse itself; and one of a matrix whose pivots need row swaps
  const Eigen::Matrix<Counted, n, n> I = A * inv;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) EXPECT_NEAR(static_cast<double>(I(i, j)), i == j ? 1.0 : 0.0, 1e-14);
  Eigen::Matrix<double, 4, 4> P;
  P << 0, 2, 1, 0, 1, 0, 0, 3, 0, 0, 4, 1, 2, 1, 0, 0;
  Eigen::Matrix<double, 4, 4> Pinv;
  EXPECT_GT((SmallLU<double, 4>::invert(P, Pinv)), 0.0);
  EXPECT_LT((P * Pinv - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-14);
}

const std::vector<MethodOps>& ops() {
  static const std::vector<MethodOps> o = count_operations(LOOPSIM_ASSETS);
  return o;
}

const MethodOps& find(const std::string& mech, const std::string& method) {
  for (const MethodOps& m : ops())
    if (m.mechanism == mech && m.method == method) return m;
  throw std::runtime_error("no counts for " + mech + " " + method);
}

TEST(OpCount, StepsAddUpToTheProductionFunctions) {
  for (const char* mech : {"shoulder", "stewart"})
    for (const char* method : {"hocm", "ictm", "pcdm"}) {
      const MethodOps& m = find(mech, method);
      EXPECT_EQ(m.checked_total, m.loop_only) << mech << " " << method;
      EXPECT_GT(m.paper_steps.mul, 0);
      EXPECT_LE(m.paper_steps.mul, m.everything.mul);
    }
}

TEST(OpCount, HocmGrowsWithNpIctmWithNj) {
  // Shoulder N_j = 3, N_p = 6; Stewart N_j = 6, N_p = 30. HOCM's paper steps
  // scale like N_p^3 (x125), ICTM's like N_L N_j^3 (x16): the paper's own
  // figures give x92.5 and x15.4.
  const double hocm = double(find("stewart", "hocm").paper_steps.mul) / find("shoulder", "hocm").paper_steps.mul;
  const double ictm = double(find("stewart", "ictm").paper_steps.mul) / find("shoulder", "ictm").paper_steps.mul;
  EXPECT_GT(hocm, 50.0);
  EXPECT_LT(ictm, 30.0);
  EXPECT_GT(hocm, 3.0 * ictm);
  // and on the Stewart platform ICTM's steps cost far less than HOCM's
  EXPECT_LT(find("stewart", "ictm").paper_steps.mul, find("stewart", "hocm").paper_steps.mul / 3);
  // the whole pipeline keeps the ordering
  EXPECT_LT(find("stewart", "ictm").everything.mul, find("stewart", "hocm").everything.mul);
}

TEST(OpCount, ReportNamesThePapersFigures) {
  const std::string r = op_count_report(ops());
  for (const char* s : {"360 / 240", "180 / 108", "126 / 81", "33300 / 19740", "2772 / 1836", "1692 / 1296",
                        "one 6x6", "4 of 3x3", "one 30x30", "7 of 6x6"})
    EXPECT_NE(r.find(s), std::string::npos) << s;
}

}  // namespace
}  // namespace loopsim

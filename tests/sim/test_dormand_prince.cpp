// The step-size controller of dopri5_advance (sim/step/dormand_prince.hpp), pinned
// on a state that moves at a constant rate (the 5th - 4th order difference is
// then zero, so the error is what the check says): a rejected try shrinks h by
// 0.9 err^-1/5 within [0.1, 0.9] and does not advance; an accepted try grows
// it by 0.9 err^-1/5 within [0.2, 5], at most 1 right after a rejection.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sim/step/dormand_prince.hpp"

namespace loopsim {
namespace {

struct Try {
  double start;  // phi[0] where the try starts
  double h;      // its step
};

// Runs dopri5_advance over T = 1 with the check's errors given try by try
// (the last one repeats), recording every try.
Dopri5Result advance(const std::vector<double>& errors, std::vector<Try>& tries) {
  Dopri5Workspace<3> w;
  PhiVector<3> phi = PhiVector<3>::Zero();
  JointVector<3> qd = JointVector<3>::Zero();
  auto f = [](const PhiVector<3>&, const JointVector<3>&, PhiVector<3>& pd, JointVector<3>& a) {
    pd.setZero();
    pd[0] = 1.0;  // phi[0] is the time
    a.setZero();
  };
  auto check = [&](const PhiVector<3>& p, const PhiVector<3>& p_new, const JointVector<3>&) {
    tries.push_back({p[0], p_new[0] - p[0]});
    return errors[std::min(tries.size(), errors.size()) - 1];
  };
  return dopri5_advance<3>(w, phi, qd, 1.0, 1e-9, f, check, [] { return false; });
}

TEST(Dopri5, ThreeRejectionsShrinkBy0_9ErrToTheMinusOneFifthAndDoNotAdvance) {
  std::vector<Try> tries;
  const double e = 8.0;
  const Dopri5Result r = advance({e, e, e, 0.5}, tries);
  ASSERT_TRUE(r.ok);
  ASSERT_GE(tries.size(), 5u);
  const double shrink = 0.9 * std::pow(e, -0.2);
  EXPECT_DOUBLE_EQ(tries[0].h, 1.0);  // the whole interval first
  for (int k = 1; k <= 3; ++k) {
    EXPECT_NEAR(tries[k].h, tries[k - 1].h * shrink, 1e-15) << "try " << k;
    EXPECT_EQ(tries[k].start, 0.0) << "a rejected try does not advance";
  }
  EXPECT_EQ(r.rejected, 3);
  // accepted at err 0.5 right after a rejection: the step does not grow
  EXPECT_DOUBLE_EQ(tries[4].start, tries[3].h);
  EXPECT_NEAR(tries[4].h, tries[3].h, 1e-15);
  // then it grows by 0.9 err^-1/5
  EXPECT_NEAR(tries[5].h, tries[4].h * 0.9 * std::pow(0.5, -0.2), 1e-15);
  EXPECT_EQ(r.accepted + r.rejected, static_cast<long>(tries.size()));
}

TEST(Dopri5, TheClampsHold) {
  std::vector<Try> tries;
  advance({1e12, 1e-12}, tries);  // a huge error shrinks by 0.1 at most, a tiny one grows by 5 at most
  ASSERT_GE(tries.size(), 3u);
  EXPECT_NEAR(tries[1].h, 0.1 * tries[0].h, 1e-15);
  EXPECT_NEAR(tries[2].h, tries[1].h, 1e-15);  // after a rejection: at most 1
  ASSERT_GE(tries.size(), 4u);
  EXPECT_NEAR(tries[3].h, std::min(5.0 * tries[2].h, 1.0 - tries[3].start), 1e-15);
}

}  // namespace
}  // namespace loopsim

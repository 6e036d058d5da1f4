// The generated families of sim/model/graph_families.hpp that bench --scaling
// and the microbenchmark time: the platform on N UPS legs closes its loops
// exactly at its closed-form home with the platform level at 1 m, has N - 1
// loops and 6 degrees of freedom for every N, is fully parallel for N = 6
// only, and under its joint springs oscillates closed about its home; the
// ladder has k loops and k degrees of freedom.
#include <gtest/gtest.h>

#include "sim/model/graph_families.hpp"
#include "sim/step/graph_simulator.hpp"

namespace loopsim {
namespace {

TEST(GraphFamilies, UpsPlatformClosesAtHomeWithSixFreedomsForEveryLegCount) {
  for (int legs = 3; legs <= 12; ++legs) {
    SCOPED_TRACE(std::to_string(legs) + " legs");
    const MechanismDesc m = ups_platform(legs);
    EXPECT_NO_THROW(validate_chains(m));
    EXPECT_EQ(fully_parallel_problem(m).empty(), legs == 6) << fully_parallel_problem(m);
    const GraphMechanism g = graph_from_chains(m);
    ASSERT_EQ(g.coordinates(), 6 * legs);
    EXPECT_EQ(g.cuts.size(), static_cast<size_t>(legs - 1));
    GraphData d = make_graph_data(g);
    const Eigen::VectorXd q = ups_platform_home(legs);
    graph_positions(g, d, q);
    graph_constraints(g, d, false);
    EXPECT_LT(d.phi.cwiseAbs().maxCoeff(), 1e-12) << "the legs meet the platform at home";
    // leg 0 carries the platform: its frame level at (0, 0, 1)
    const ChainGraphIndex ix = chain_graph_index(m);
    const int carrier = ix.platform_body;
    const Eigen::Vector3d p = d.p[carrier] + d.R[carrier] * m.chains[0].platform_frame.p;
    const Eigen::Matrix3d R = d.R[carrier] * m.chains[0].platform_frame.R;
    EXPECT_LT((p - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12);
    EXPECT_LT((R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    graph_constraint_rank(d);
    EXPECT_EQ(d.rank, 6 * (legs - 1));
    EXPECT_EQ(d.dof, 6);
  }
}

TEST(GraphFamilies, UpsPlatformOscillatesClosedAboutItsHomeUnderItsSprings) {
  for (int legs : {3, 6, 12}) {
    SCOPED_TRACE(std::to_string(legs) + " legs");
    const GraphFamilyMember f = ups_platform_member(legs);
    GraphSimulator sim(f.mechanism, f.gravity, 1e-3, f.home);
    sim.set_independent_rates(Eigen::VectorXd::Constant(sim.data().dof, f.rate));
    double moved = 0.0, closure = 0.0;
    for (int s = 0; s < 1000; ++s) {
      const Eigen::VectorXd tau = -f.stiffness.cwiseProduct(sim.q() - f.home);
      sim.step(tau);
      moved = std::max(moved, (sim.q() - f.home).cwiseAbs().maxCoeff());
      closure = std::max(closure, sim.closure());
    }
    EXPECT_GT(moved, 1e-3) << "it moves";
    EXPECT_LT(moved, 0.2) << "and stays near its home (rad or m)";
    EXPECT_LT(closure, 1e-12);
  }
}

TEST(GraphFamilies, LadderHasOneLoopAndOneFreedomPerLevel) {
  for (int k : {1, 5, 16}) {
    const GraphFamilyMember f = four_bar_ladder_member(k);
    GraphSimulator sim(f.mechanism, f.gravity, 1e-3, f.home);
    EXPECT_EQ(sim.mechanism().coordinates(), 3 * k);
    EXPECT_EQ(sim.mechanism().cuts.size(), static_cast<size_t>(k));
    EXPECT_EQ(sim.data().dof, k);
    EXPECT_LT(sim.closure(), 1e-13);
  }
}

}  // namespace
}  // namespace loopsim

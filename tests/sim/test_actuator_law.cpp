// A law changed under a running simulation (Simulation::set_actuator_law,
// loopsim view's tuning): read from the next control instant on, at once when
// the run sits on one; the grid of instants stays the scene's.
#include <gtest/gtest.h>

#include "fixtures.hpp"
#include "sim/step/simulation.hpp"

namespace loopsim {
namespace {

Snapshot run(Simulation& sim, int steps) {
  for (int k = 0; k < steps; ++k) sim.step();
  Snapshot s;
  sim.observe(s);
  return s;
}

TEST(ActuatorLawChange, AtTheStartItIsTheSceneWithThatLaw) {
  Scene s = test::scene("stewart-track");
  std::unique_ptr<Simulation> live = make_simulation(s);
  ActuatorLaw law = live->scene().actuator;
  law.kp = 4000;
  law.kd = 150;
  live->set_actuator_law(law);
  Scene tuned = s;
  tuned.actuator.kp = 4000;
  tuned.actuator.kd = 150;
  std::unique_ptr<Simulation> from_start = make_simulation(tuned);
  const Snapshot a = run(*live, 200), b = run(*from_start, 200);
  for (size_t i = 0; i < a.bodies.size(); ++i) ASSERT_EQ(a.bodies[i].x, b.bodies[i].x) << "body " << i;
  for (size_t i = 0; i < a.tau_a.size(); ++i) EXPECT_EQ(a.tau_a[i], b.tau_a[i]);
  std::unique_ptr<Simulation> own = make_simulation(s);
  EXPECT_NE(run(*own, 200).bodies[0].x, a.bodies[0].x) << "the gains matter";
}

TEST(ActuatorLawChange, BetweenInstantsTheHeldEffortStaysUntilTheNextOne) {
  Scene s = test::scene("stewart-track");
  s.actuator.period = 0.004;  // four steps of 1 ms
  std::unique_ptr<Simulation> sim = make_simulation(s);
  const Snapshot at1 = run(*sim, 1);
  ActuatorLaw law = sim->scene().actuator;
  law.kind = ActuatorLaw::Kind::Constant;
  law.constant.assign(6, 7.5);
  sim->set_actuator_law(law);
  const Snapshot at3 = run(*sim, 2);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(at3.tau_a[i], at1.tau_a[i]) << "held until t = 4 ms";
  const Snapshot at4 = run(*sim, 1);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(at4.tau_a[i], 7.5) << "the new law from t = 4 ms";
  EXPECT_DOUBLE_EQ(sim->scene().actuator.period, 0.004);
}

}  // namespace
}  // namespace loopsim

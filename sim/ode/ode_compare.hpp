// OdeComparison: the ODE world (ode_world.hpp) run beside a Simulation in
// lockstep, for `loopsim simulate --compare-ode` and the tests.
//
// After every step of the minimal model, follow() steps the ODE world until it
// has caught up (its step may differ: each must divide the control period of
// an actuated scene). With drive "replay" it first hands the ODE world the
// minimal model's effort whenever that step opened a control period, so both
// worlds hold the same effort over the same period.
#pragma once

#include <memory>
#include <string>

#include "sim/ode/ode_world.hpp"
#include "sim/step/simulation.hpp"

namespace loopsim {

struct Deviation {
  double pos = 0.0;  // distance between the two platform positions, m
  double rot = 0.0;  // angle between the two platform orientations, rad
};
Deviation platform_deviation(const Snapshot& minimal, const Snapshot& ode);

// What simulate and render report of a comparison: the last deviation and the
// largest deviation and loop-closure violations over the recorded instants.
struct ComparisonStats {
  Deviation last, largest;
  double closure_max = 0.0, ode_closure_max = 0.0;
  // ode: null without the ODE world (only the minimal closure is kept)
  void record(const Snapshot& minimal, const Snapshot* ode);
};

// Output rows every `every` minimal steps (and the last one) must fall on ODE
// steps too; `what` names the flag or field in the error.
void check_ode_rows(const Scene& s, long every, const std::string& what);

class OdeComparison {
 public:
  // Builds the ODE world at the simulation's current state (its start).
  explicit OdeComparison(Simulation& sim);
  void follow();                 // after sim.step()
  bool aligned() const;          // both worlds at the same instant
  OdeWorld& world() { return *ode_; }
  double ode_seconds() const { return ode_seconds_; }  // wall time inside OdeWorld::step
  long ode_steps() const { return ode_->steps(); }

 private:
  Simulation& sim_;
  std::unique_ptr<OdeWorld> ode_;
  Snapshot probe_;
  long sim_steps_per_control_ = 0;  // 0: no actuation
  bool replay_ = false;
  double ode_seconds_ = 0.0;
};

}  // namespace loopsim

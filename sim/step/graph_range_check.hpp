// The scene's "limits" policy on the general path (graph_scene.hpp): after
// every step, a joint outside its range (GraphJoint::lower, upper) stops the
// run (SimulationError, exit 3, naming the joint, its value and the time),
// is counted for one warning line at the end, or is ignored.
#pragma once

#include <cstdio>
#include <string>

#include "sim/model/solver.hpp"
#include "sim/step/graph_simulator.hpp"

namespace loopsim {

class GraphRangeCheck {
 public:
  explicit GraphRangeCheck(Policy policy) : policy_(policy) {}

  void after_step(const GraphSimulator& sim) {
    if (policy_ == Policy::Ignore) return;
    const int j = sim.joint_out_of_range();
    if (j < 0) return;
    const GraphJoint& joint = sim.mechanism().joints[j];
    char buf[320];
    std::snprintf(buf, sizeof buf, "joint '%s' left its range at t = %.6f s: %.6g %s, range [%.6g, %.6g] (scene \"limits\": %s)",
                  joint.name.c_str(), sim.time(), sim.q()[j], joint.type == JointType::Prismatic ? "m" : "rad",
                  joint.lower, joint.upper, policy_name(policy_));
    if (policy_ == Policy::Stop) throw SimulationError("graph mechanism '" + sim.mechanism().name + "': " + buf);
    if (steps_outside_++ == 0) first_ = buf;
  }

  // "" where no step ended outside a range, else one line for stderr.
  std::string warning() const {
    if (steps_outside_ == 0) return "";
    return "warning: " + std::to_string(steps_outside_) + " step" + (steps_outside_ == 1 ? "" : "s") +
           " ended with a joint outside its range; the first: " + first_;
  }

 private:
  Policy policy_;
  long steps_outside_ = 0;
  std::string first_;
};

}  // namespace loopsim

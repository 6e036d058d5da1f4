// Simulation: the runtime face of Simulator<N>, chosen by the mechanism's
// task space (planar: N = 3, spatial: N = 6).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/algorithm/platform_wrench.hpp"
#include "sim/model/scene.hpp"
#include "sim/model/snapshot.hpp"
#include "sim/pack/chain_pack.hpp"

namespace loopsim {

// Conditioning of the initial configuration, for `loopsim inspect`.
struct ConditionReport {
  std::vector<double> q_home;    // actuated coordinates at the home pose
  std::vector<double> q_start;   // actuated coordinates at the start of the scene
  double rcond_A = 0.0;          // HOCM [A] (N_p x N_p)
  double rcond_G_ua = 0.0;       // ICTM [G_u^a] (N_a x N_o)
  std::vector<double> rcond_chain;  // each chain's [rG_phi^u]
};

class Simulation {
 public:
  virtual ~Simulation() = default;
  virtual int dof() const = 0;
  virtual double time() const = 0;
  virtual long steps() const = 0;
  virtual void step() = 0;              // allocates nothing
  virtual void observe(Snapshot& s) = 0;  // the current state
  virtual long fallbacks() const = 0;     // ICTM evaluations done by HOCM
  // An external wrench on the platform from the next step on (platform_wrench.hpp).
  virtual void set_platform_wrench(const PlatformWrench& w) = 0;
  // A new actuator law from the next control instant on (Simulator::set_actuator_law).
  virtual void set_actuator_law(const ActuatorLaw& law) = 0;
  virtual long evaluations() const = 0;   // forward-dynamics evaluations so far
  virtual long partition_switches() const = 0;  // changes of the independent joints (partition.hpp)
  // The checks of simulator.hpp that warned instead of stopping.
  struct Warnings {
    long defect_steps = 0, limit_steps = 0, balance_steps = 0;
    std::string first_defect, first_limit, first_balance;  // the first message of each
  };
  virtual Warnings warnings() const = 0;
  virtual double defect_worst() const = 0;  // largest relative energy defect of a step so far
  virtual double balance_worst() const = 0;  // largest relative energy balance error of the run so far
  virtual long rk45_steps() const = 0;      // accepted rk45 steps (rejected ones in rk45_rejected)
  virtual long rk45_rejected() const = 0;
  virtual double worst_rcond_chain() const = 0;
  virtual double worst_rcond_mech() const = 0;
  virtual const Scene& scene() const = 0;
  virtual ConditionReport conditioning() = 0;  // at the current state
  // The actuator efforts that hold the mechanism still at its current pose
  // (inverse dynamics at zero rates and accelerations: gravity's load),
  // per actuated joint; empty where the actuators cannot hold it (singular).
  virtual std::vector<double> holding_efforts() const = 0;
  // The instruction set of the chain pack ("avx512", "avx2"), or "off": one
  // chain at a time (chain_pack.hpp: ICTM's evaluations, and the closure
  // projection where it goes chain by chain).
  virtual const char* chain_pack() const = 0;
  // Body names in snapshot order (platform first).
  std::vector<std::string> body_names() const;
};

// simd: the chain pack's instruction set (Simulator).
std::unique_ptr<Simulation> make_simulation(const Scene& scene, PackIsa simd = widest_pack_isa());

}  // namespace loopsim

#include "sim/step/simulation.hpp"

#include <memory>

#include "sim/step/simulator.hpp"

namespace loopsim {
namespace {

template <int N>
class SimulationN final : public Simulation {
 public:
  SimulationN(const Scene& s, PackIsa simd) : sim_(s, simd) {}
  int dof() const override { return N; }
  double time() const override { return sim_.time(); }
  long steps() const override { return sim_.steps(); }
  void step() override { sim_.step(); }
  void observe(Snapshot& s) override { sim_.observe(s); }
  long fallbacks() const override { return sim_.fallbacks(); }
  void set_platform_wrench(const PlatformWrench& w) override { sim_.set_platform_wrench(w); }
  void set_actuator_law(const ActuatorLaw& law) override { sim_.set_actuator_law(law); }
  long partition_switches() const override { return sim_.partition_switches(); }
  long evaluations() const override { return const_cast<Simulator<N>&>(sim_).data().evaluations; }
  Warnings warnings() const override {
    const auto& w = sim_.warnings();
    return {w.defect_steps, w.limit_steps, w.balance_steps, w.first_defect, w.first_limit, w.first_balance};
  }
  double defect_worst() const override { return sim_.defect_worst(); }
  double balance_worst() const override { return sim_.balance_worst(); }
  long rk45_steps() const override { return sim_.rk45_accepted(); }
  long rk45_rejected() const override { return sim_.rk45_rejected(); }
  double worst_rcond_chain() const override { return sim_.worst_rcond_chain(); }
  double worst_rcond_mech() const override { return sim_.worst_rcond_mech(); }
  const char* chain_pack() const override {
    return pack_isa_name(sim_.model().pack ? sim_.model().pack->isa : PackIsa::Off);
  }
  const Scene& scene() const override { return sim_.scene(); }
  ConditionReport conditioning() override {
    ConditionReport rep;
    const Model<N>& m = sim_.model();
    Data<N>& d = sim_.data();
    rep.q_home.assign(sim_.q_home().data(), sim_.q_home().data() + N);
    for (int r = 0; r < N; ++r) rep.q_start.push_back(sim_.phi()[Model<N>::phi_index(r, m.chains[r].actuated)]);
    open_chain_positions(m, d, sim_.phi());
    hocm_first_order(m, d);
    rep.rcond_A = d.rcond_mech;
    for (int r = 0; r < N; ++r) {
      d.luN.compute(d.J[r]);
      rep.rcond_chain.push_back(d.luN.rcond());
    }
    const long fb = d.fallbacks;
    ictm_first_order(m, d, 0.0);
    d.fallbacks = fb;
    rep.rcond_G_ua = d.rcond_mech;
    return rep;
  }
  std::vector<double> holding_efforts() const override {
    const Model<N>& m = sim_.model();
    auto d = std::make_unique<Data<N>>(const_cast<Simulator<N>&>(sim_).data());  // the run's own stays as it is
    const JointVector<N> zero = JointVector<N>::Zero();
    const JointVector<N> T =
        inverse_dynamics(m, *d, sim_.constraint_settings(), sim_.scene().gravity, sim_.phi(), zero, zero);
    JointVector<N> tau;
    if (!actuator_efforts(m, *d, T, tau)) return {};
    return std::vector<double>(tau.data(), tau.data() + N);
  }

 private:
  Simulator<N> sim_;
};

}  // namespace

std::vector<std::string> Simulation::body_names() const {
  const MechanismDesc& m = scene().mechanism;
  std::vector<std::string> names{m.platform.name};
  for (const auto& c : m.chains)
    for (const auto& b : c.bodies) names.push_back(b.name);
  return names;
}

std::unique_ptr<Simulation> make_simulation(const Scene& scene, PackIsa simd) {
  if (scene.mechanism.task == TaskSpace::Planar) return std::make_unique<SimulationN<3>>(scene, simd);
  return std::make_unique<SimulationN<6>>(scene, simd);
}

}  // namespace loopsim

// The closed-chain dynamics against Lagrange's equations.
//
// The kinetic and potential energy are taken only from what a snapshot says
// about the bodies (centre of mass x, its velocity v, angular velocity w and
// orientation R, the columns of the trajectory CSV) and from the masses and
// inertias of the mechanism file:
//
//   T(q, qd) = sum_b 1/2 m_b |v_b|^2 + 1/2 w_b^T R_b I_b R_b^T w_b,
//   V(q)     = -sum_b m_b g . x_b,
//
// with q the actuated coordinates, the other joints put on the loop-closure
// manifold by the simulator's Newton solve (project_to_closure) and the joint
// rates by the rate map (kinematics()). Lagrange's equations
//
//   Q = d/dt (dT/dqd) - dT/dq + dV/dq
//
// are formed by finite differences and compared with the model's generalized
// forces T_a = I_aa qdd + C_a (inverse dynamics) at random states of both
// mechanisms and of their variants with the platform's centre of mass off its
// frame origin and full inertias (tests/data/). dT/dqd is exact by a central
// difference of unit step (T is quadratic in qd); d/dt and d/dq are fourth-order
// central differences (truncation ~h^4, round-off ~1e-16 / h).
//
// The inverse-then-forward round trips of test_closed_chain_dynamics share
// every line of kinematics and dynamics with what they check; this test shares
// only the position and rate kinematics that produce the observables.
#include <gtest/gtest.h>

#include <cstdio>

#include "fixtures.hpp"
#include "sim/io/scene_file.hpp"

namespace loopsim {
namespace {

// Largest |Q - T_a| relative to the largest |T_a| (at least 1 N or N m).
// Measured: below 1e-9 on the code; removing the platform's gyroscopic term
// or a velocity-product term gives 1e-2 and more.
constexpr double kLagrange = 1e-7;
constexpr double kComPlacement = 1e-12;  // m: bodies' centres of mass where the file puts them

template <int N>
struct Lagrangian {
  Simulator<N>& sim;
  const MechanismDesc& md;
  Eigen::Vector3d g;
  PhiVector<N> base;  // a closed state; every solve starts from it (same branch)

  const Model<N>& m() const { return sim.model(); }
  Data<N>& d() { return sim.data(); }

  JointVector<N> actuated(const PhiVector<N>& phi) const {
    JointVector<N> q;
    for (int r = 0; r < N; ++r) q[r] = phi[Model<N>::phi_index(r, m().chains[r].actuated)];
    return q;
  }

  PhiVector<N> closed(const JointVector<N>& q) {
    PhiVector<N> phi = base;
    for (int r = 0; r < N; ++r) phi[Model<N>::phi_index(r, m().chains[r].actuated)] = q[r];
    const ClosureResult res = project_to_closure(m(), d(), phi);
    if (!res.converged) throw std::runtime_error("loop-closure solve failed");
    return phi;
  }

  Snapshot observe(const JointVector<N>& q, const JointVector<N>& qd) {
    const PhiVector<N> phi = closed(q);
    ConstraintSettings s;
    s.method = Method::Hocm;
    kinematics(m(), d(), s, phi, qd);
    Snapshot snap;
    fill_observables(m(), d(), g, snap);
    return snap;
  }

  std::vector<const BodyDesc*> bodies() const {
    std::vector<const BodyDesc*> b{&md.platform};
    for (const ChainDesc& c : md.chains)
      for (const BodyDesc& body : c.bodies) b.push_back(&body);
    return b;
  }

  double kinetic(const Snapshot& s) const {
    const auto b = bodies();
    double T = 0.0;
    for (size_t i = 0; i < b.size(); ++i) {
      const BodyState& x = s.bodies.at(i);
      const Eigen::Matrix3d R = x.q.normalized().toRotationMatrix();
      T += 0.5 * b[i]->mass * x.v.squaredNorm() + 0.5 * x.w.dot(R * b[i]->inertia * R.transpose() * x.w);
    }
    return T;
  }
  double potential(const Snapshot& s) const {
    const auto b = bodies();
    double V = 0.0;
    for (size_t i = 0; i < b.size(); ++i) V -= b[i]->mass * g.dot(s.bodies.at(i).x);
    return V;
  }
  double T(const JointVector<N>& q, const JointVector<N>& qd) { return kinetic(observe(q, qd)); }
  double L(const JointVector<N>& q, const JointVector<N>& qd) {
    const Snapshot s = observe(q, qd);
    return kinetic(s) - potential(s);
  }

  // dT/dqd: T is a quadratic form in qd, so a central difference of any step is exact.
  JointVector<N> momentum(const JointVector<N>& q, const JointVector<N>& qd) {
    JointVector<N> p;
    for (int i = 0; i < N; ++i) {
      JointVector<N> a = qd, b = qd;
      a[i] += 1.0;
      b[i] -= 1.0;
      p[i] = 0.5 * (T(q, a) - T(q, b));
    }
    return p;
  }

  // Q = d/dt (dT/dqd) - dL/dq (fourth-order central differences).
  JointVector<N> generalized_forces(const JointVector<N>& q, const JointVector<N>& qd, const JointVector<N>& qdd,
                                    double h) {
    auto along = [&](double t) {
      return momentum(q + t * qd + 0.5 * t * t * qdd, qd + t * qdd);
    };
    const JointVector<N> dp = (-along(2 * h) + 8 * along(h) - 8 * along(-h) + along(-2 * h)) / (12 * h);
    JointVector<N> dL;
    for (int i = 0; i < N; ++i) {
      auto at = [&](double t) {
        JointVector<N> x = q;
        x[i] += t;
        return L(x, qd);
      };
      dL[i] = (-at(2 * h) + 8 * at(h) - 8 * at(-h) + at(-2 * h)) / (12 * h);
    }
    return dp - dL;
  }

  // Every body's centre of mass where the mechanism file puts it: on its link
  // frame (the joint frame origin a snapshot reports) at the file's com; the
  // platform's at the frame every chain carries it to (platform_frame).
  double com_placement_error(const Snapshot& s) const {
    double worst = 0.0;
    int k = 1;
    const Eigen::Matrix3d RP = s.bodies[0].q.normalized().toRotationMatrix();
    for (int r = 0; r < N; ++r) {
      const ChainDesc& c = md.chains[r];
      for (const BodyDesc& b : c.bodies) {
        const Eigen::Matrix3d R = s.bodies[k].q.normalized().toRotationMatrix();
        worst = std::max(worst, (s.bodies[k].x - (s.joints[r * N + b.link].p + R * b.com)).norm());
        ++k;
      }
      // last link frame L: R_P = R_L R_end, o_P = p_L + R_L t_end
      const Eigen::Matrix3d RL = RP * c.platform_frame.R.transpose();
      const Eigen::Vector3d oP = s.chain_ends[r] + RL * c.platform_frame.p;
      worst = std::max(worst, (s.bodies[0].x - (oP + RP * md.platform.com)).norm());
    }
    return worst;
  }
};

template <int N>
void check_lagrange(const std::string& scene_file, const Eigen::Vector3d& gravity, double spread, double rate) {
  Scene scene = load_scene(scene_file);
  scene.gravity = gravity;
  Simulator<N> sim(scene);
  std::mt19937 rng(17);
  double worst = 0.0;
  for (int trial = 0; trial < 4; ++trial) {
    const PhiVector<N> phi = test::random_closed_state(sim, rng, spread);
    Lagrangian<N> lag{sim, sim.scene().mechanism, gravity, phi};
    const JointVector<N> q = lag.actuated(phi);
    const JointVector<N> qd = test::random_vector<N>(rng, rate), qdd = test::random_vector<N>(rng, 2 * rate);
    const JointVector<N> Q = lag.generalized_forces(q, qd, qdd, 1e-4);
    EXPECT_LT(lag.com_placement_error(lag.observe(q, qd)), kComPlacement) << scene_file << " trial " << trial;
    for (Method method : {Method::Hocm, Method::Ictm, Method::Pcdm}) {
      ConstraintSettings s;
      s.method = method;
      const JointVector<N> Ta = inverse_dynamics(sim.model(), sim.data(), s, gravity, phi, qd, qdd);
      const double err = (Q - Ta).cwiseAbs().maxCoeff() / std::max(1.0, Ta.cwiseAbs().maxCoeff());
      worst = std::max(worst, err);
      EXPECT_LT(err, kLagrange) << scene_file << " " << method_name(method) << " trial " << trial << "\n  Lagrange "
                                << Q.transpose() << "\n  model    " << Ta.transpose();
    }
  }
  std::printf("%s, gravity %g: largest relative |Q_Lagrange - (I_aa qdd + C_a)| %.3e\n", scene_file.c_str(),
              gravity.norm(), worst);
}

const Eigen::Vector3d kNoGravity = Eigen::Vector3d::Zero();

TEST(Lagrange, PlanarShoulderModelSatisfiesLagrangesEquations) {
  check_lagrange<3>(test::scene_path(test::shoulder), kNoGravity, 0.3, 3.0);
  check_lagrange<3>(test::scene_path(test::shoulder), Eigen::Vector3d(0, -9.81, 0), 0.3, 3.0);
}
TEST(Lagrange, StewartPlatformModelSatisfiesLagrangesEquations) {
  check_lagrange<6>(test::scene_path(test::stewart), kNoGravity, 0.08, 1.0);
  check_lagrange<6>(test::scene_path(test::stewart), Eigen::Vector3d(0, 0, -9.81), 0.08, 1.0);
}
TEST(Lagrange, OffCentreFullInertiaShoulderSatisfiesLagrangesEquations) {
  check_lagrange<3>(test::data_path("shoulder-offset-track"), kNoGravity, 0.3, 3.0);
  check_lagrange<3>(test::data_path("shoulder-offset-track"), Eigen::Vector3d(0, -9.81, 0), 0.3, 3.0);
}
TEST(Lagrange, OffCentreFullInertiaStewartPlatformSatisfiesLagrangesEquations) {
  check_lagrange<6>(test::data_path("stewart-offset-track"), kNoGravity, 0.08, 1.0);
  check_lagrange<6>(test::data_path("stewart-offset-track"), Eigen::Vector3d(0, 0, -9.81), 0.08, 1.0);
}

}  // namespace
}  // namespace loopsim

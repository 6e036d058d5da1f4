// Invariance: a mechanism written another way moves the same.
//
// Each test builds a transformed copy of a scene in memory — the whole
// mechanism rotated and moved, mirrored, a link frame or a joint's zero
// re-expressed, joint axes reversed, the chains reordered, the units of
// length and time changed — and checks that the simulated motion, mapped back, is the
// original's up to round-off: body positions relative to the mechanism's
// size, velocities relative to the motion's largest, energy changes relative
// to the motion's own energy (kinetic + |work|), actuated coordinates
// relative to their own scale. A shortcut taken from the data (model.hpp's
// flags, the chain pack's lanes) that holds only nearly, or a threshold in
// absolute units, breaks one of them.
// Every test runs with the chain pack and, in a child process, without it
// (Invariance.HoldsOneChainAtATime).
//
//   [1] pose helpers, the transforms of a scene
//   [2] recording a run, comparing two
//   [3] the shortcuts of model.hpp against the general products
//   [4] the invariance tests
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>

#include <Eigen/Geometry>

#include "fixtures.hpp"
#include "sim/algorithm/chain_dynamics.hpp"
#include "sim/step/simulation.hpp"
#include "sim/io/scene_file.hpp"

namespace loopsim {
namespace {

// [1] ---------------------------------------------------------------------

Pose compose(const Pose& a, const Pose& b) { return {a.R * b.R, a.p + a.R * b.p}; }
Pose inverse(const Pose& a) { return {a.R.transpose(), -(a.R.transpose() * a.p)}; }
Eigen::Matrix3d rotation(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// How a transformed run maps back onto the original: positions x = A^T (x' -
// d) / s, times t = t' / time; its actuated coordinate i is the original's
// coordinate from[i] times sign[i] and scale[i], shifted by shift[i].
struct RunMap {
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  double s = 1.0, time = 1.0;
  std::array<int, 6> from{0, 1, 2, 3, 4, 5};
  std::array<double, 6> sign{1, 1, 1, 1, 1, 1}, scale{1, 1, 1, 1, 1, 1}, shift{};
};

struct Transformed {
  Scene scene;
  RunMap map;
};

int dof(const Scene& s) { return task_dim(s.mechanism.task); }

// The whole mechanism under the rigid motion X: the base's joint frames, the
// home and initial poses, gravity.
Transformed moved(Scene s, const Pose& X) {
  for (ChainDesc& c : s.mechanism.chains) c.joints[0].origin = compose(X, c.joints[0].origin);
  s.mechanism.home = compose(X, s.mechanism.home);
  s.initial.pose = compose(X, s.initial.pose);
  s.gravity = X.R * s.gravity;
  return {s, {X.R, X.p}};
}

// The mirror image under the reflection M: every relative frame (R, t) becomes
// (M R M, M t); a revolute's axis a becomes -M a (M Rot(a, q) M = Rot(-M a, q),
// the angles unchanged), a prismatic's M a.
Transformed mirrored(Scene s, const Eigen::Matrix3d& M) {
  auto mirror = [&](Pose& X) { X = {M * X.R * M, M * X.p}; };
  auto mirror_body = [&](BodyDesc& b) {
    b.com = M * b.com;
    b.inertia = M * b.inertia * M;
  };
  MechanismDesc& m = s.mechanism;
  for (ChainDesc& c : m.chains) {
    for (JointDesc& j : c.joints) {
      mirror(j.origin);
      j.axis = j.type == JointType::Revolute ? Eigen::Vector3d(-(M * j.axis)) : Eigen::Vector3d(M * j.axis);
    }
    mirror(c.platform_frame);
    for (BodyDesc& b : c.bodies) mirror_body(b);
  }
  mirror_body(m.platform);
  mirror(m.home);
  mirror(s.initial.pose);
  s.gravity = M * s.gravity;
  return {s, {M}};
}

// Joint (r, j)'s coordinate q' = sign q (sign -1: its axis reversed) shifted
// by -q0 (its zero moved to q = q0): seed, range, start and the actuator's
// reference follow.
void recoordinate(Scene& s, RunMap& map, int r, int j, double sign, double q0) {
  JointDesc& jd = s.mechanism.chains[r].joints[j];
  if (q0 != 0.0) {
    const Pose zero = jd.type == JointType::Revolute ? Pose{rotation(q0, jd.axis), Eigen::Vector3d::Zero()}
                                                     : Pose{Eigen::Matrix3d::Identity(), jd.axis * q0};
    jd.origin = compose(jd.origin, zero);
  }
  if (sign < 0) jd.axis = -jd.axis;
  auto coordinate = [&](double q) { return sign * (q - q0); };
  jd.seed = coordinate(jd.seed);
  const double lo = jd.lower, hi = jd.upper;
  if (lo > -1e300) jd.lower = sign > 0 ? coordinate(lo) : coordinate(hi);
  if (hi < 1e300) jd.upper = sign > 0 ? coordinate(hi) : coordinate(lo);
  if (!jd.actuated) return;
  ActuatorLaw& law = s.actuator;
  if (!s.initial.actuated_positions.empty()) s.initial.actuated_positions[r] = coordinate(s.initial.actuated_positions[r]);
  if (!s.initial.actuated_velocities.empty()) s.initial.actuated_velocities[r] *= sign;
  if (!law.amplitude.empty()) law.amplitude[r] *= sign;
  if (!law.constant.empty()) law.constant[r] *= sign;
  map.sign[r] = sign;
  map.shift[r] = -sign * q0;
}

// The link frame carried by joint (r, j) re-expressed: C' = C X with X =
// (Q, d), d along the axis for a revolute. The joint's origin becomes origin
// X and its axis Q^T a; whatever the link carries (the next joint's origin or
// the platform frame, its bodies) X^-1 times what it was.
void reexpress_link(Scene& s, int r, int j, const Pose& X) {
  ChainDesc& c = s.mechanism.chains[r];
  JointDesc& jd = c.joints[j];
  jd.origin = compose(jd.origin, X);
  jd.axis = X.R.transpose() * jd.axis;
  Pose& carried = j + 1 < dof(s) ? c.joints[j + 1].origin : c.platform_frame;
  carried = compose(inverse(X), carried);
  for (BodyDesc& b : c.bodies)
    if (b.link == j) {
      b.com = X.R.transpose() * (b.com - X.p);
      b.inertia = X.R.transpose() * b.inertia * X.R;
    }
}

// Chain i of the result is chain order[i] of s.
Transformed permuted(Scene s, const std::vector<int>& order) {
  Transformed t{s, {}};
  auto permute = [&](std::vector<double>& v) {
    if (v.empty()) return;
    std::vector<double> w(v.size());
    for (size_t i = 0; i < order.size(); ++i) w[i] = v[order[i]];
    v = w;
  };
  for (size_t i = 0; i < order.size(); ++i) {
    t.scene.mechanism.chains[i] = s.mechanism.chains[order[i]];
    t.map.from[i] = order[i];
  }
  permute(t.scene.initial.actuated_positions);
  permute(t.scene.initial.actuated_velocities);
  permute(t.scene.actuator.amplitude);
  permute(t.scene.actuator.phase);
  permute(t.scene.actuator.constant);
  return t;
}

// Every length x k and every time x T, masses kept: inertias x k^2, gravity
// x k / T^2, a force x k / T^2, a torque and an energy x k^2 / T^2; angles do
// not change.
Transformed scaled(Scene s, double k, double T = 1.0) {
  Transformed t{s, {}};
  t.map.s = k;
  t.map.time = T;
  MechanismDesc& m = t.scene.mechanism;
  auto scale_body = [&](BodyDesc& b) {
    b.com *= k;
    b.inertia *= k * k;
  };
  bool revolute_actuators = false;
  for (size_t r = 0; r < m.chains.size(); ++r) {
    ChainDesc& c = m.chains[r];
    for (JointDesc& j : c.joints) {
      j.origin.p *= k;
      if (j.actuated) revolute_actuators = j.type == JointType::Revolute;
      if (j.type == JointType::Prismatic) {
        j.seed *= k;
        if (j.lower > -1e300) j.lower *= k;
        if (j.upper < 1e300) j.upper *= k;
      }
    }
    c.platform_frame.p *= k;
    for (BodyDesc& b : c.bodies) scale_body(b);
  }
  scale_body(m.platform);
  m.home.p *= k;
  t.scene.initial.pose.p *= k;
  t.scene.gravity *= k / (T * T);
  t.scene.solver.dt *= T;
  ActuatorLaw& law = t.scene.actuator;
  const double coordinate = revolute_actuators ? 1.0 : k, effort = (revolute_actuators ? k * k : k) / (T * T);
  law.kp *= effort / coordinate;
  law.kd *= effort * T / coordinate;
  law.period *= T;
  law.frequency /= T;
  for (double& a : law.amplitude) a *= coordinate;
  for (double& a : law.constant) a *= effort;
  for (double& a : t.scene.initial.actuated_positions) a *= coordinate;
  for (double& a : t.scene.initial.actuated_velocities) a *= coordinate / T;
  t.map.scale.fill(coordinate);
  return t;
}

// [2] ---------------------------------------------------------------------

struct Sample {
  double t = 0.0, energy = 0.0, work = 0.0;
  std::vector<double> q_a;
  std::map<std::string, BodyState> bodies;
};
struct Run {
  std::vector<Sample> samples;
  std::string pack, error;
  long switches = 0;  // changes of the independent joints
};

Run record(const Scene& scene, double duration, int every = 10) {
  Run run;
  try {
    std::unique_ptr<Simulation> sim = make_simulation(scene);
    run.pack = sim->chain_pack();
    const std::vector<std::string> names = sim->body_names();
    const long steps = std::lround(duration / scene.solver.dt);
    Snapshot snap;
    for (long k = 0; k <= steps; ++k) {
      if (k > 0) sim->step();
      if (k % every != 0 && k != steps) continue;
      sim->observe(snap);
      Sample s{snap.t, snap.energy, snap.work, snap.q_a, {}};
      for (size_t b = 0; b < names.size(); ++b) s.bodies[names[b]] = snap.bodies[b];
      run.samples.push_back(std::move(s));
    }
    run.switches = sim->partition_switches();
  } catch (const std::exception& e) {
    run.error = e.what();
  }
  return run;
}

// The largest deviations of a transformed run from the original, each
// relative to its own scale.
struct Deviation {
  double position = 0.0, velocity = 0.0, energy = 0.0, coordinate = 0.0;
  double worst() const { return std::max({position, velocity, energy, coordinate}); }
};
std::ostream& operator<<(std::ostream& o, const Deviation& d) {
  return o << "position " << d.position << ", velocity " << d.velocity << ", energy " << d.energy
           << ", actuated coordinates " << d.coordinate;
}

Deviation deviation(const Scene& scene, const Run& a, const Run& b, const RunMap& map) {
  Deviation dev;
  const int n = dof(scene);
  double size = 0.0, speed = 0.0, motion_energy = 0.0;
  std::vector<double> coordinate_scale(n, 0.0);
  std::map<std::string, double> mass{{scene.mechanism.platform.name, scene.mechanism.platform.mass}};
  for (const ChainDesc& c : scene.mechanism.chains)
    for (const BodyDesc& body : c.bodies) mass[body.name] = body.mass;
  for (const Sample& s : a.samples) {
    double kinetic = 0.0;
    for (const auto& [name, x] : s.bodies) {
      for (const auto& [other, y] : s.bodies) size = std::max(size, (x.x - y.x).norm());
      speed = std::max(speed, x.v.norm());
      kinetic += 0.5 * mass[name] * x.v.squaredNorm();
    }
    motion_energy = std::max(motion_energy, kinetic + std::abs(s.work));
    for (int i = 0; i < n; ++i) coordinate_scale[i] = std::max(coordinate_scale[i], std::abs(s.q_a[i]));
  }
  const double v_unit = map.s / map.time, e_unit = v_unit * v_unit, e0a = a.samples[0].energy, e0b = b.samples[0].energy;
  for (size_t k = 0; k < a.samples.size() && k < b.samples.size(); ++k) {
    const Sample &x = a.samples[k], &y = b.samples[k];
    for (const auto& [name, body] : x.bodies) {
      const BodyState& other = y.bodies.at(name);
      const Eigen::Vector3d p = map.A.transpose() * (other.x - map.d) / map.s;
      const Eigen::Vector3d v = map.A.transpose() * other.v / v_unit;
      dev.position = std::max(dev.position, (p - body.x).norm() / size);
      dev.velocity = std::max(dev.velocity, (v - body.v).norm() / speed);
    }
    const double de = ((y.energy - e0b) / e_unit - (x.energy - e0a)), dw = y.work / e_unit - x.work;
    dev.energy = std::max({dev.energy, std::abs(de) / motion_energy, std::abs(dw) / motion_energy});
    for (int i = 0; i < n; ++i) {
      const int f = map.from[i];
      const double q = (y.q_a[i] - map.shift[i]) / (map.sign[i] * map.scale[i]);
      dev.coordinate = std::max(dev.coordinate, std::abs(q - x.q_a[f]) / std::max(1.0, coordinate_scale[f]));
    }
  }
  return dev;
}

// Round-off of a run: an rk4 step's rounding, grown over the run (measured
// up to 1e-11; shoulder-coast's three passes through full extension amplify
// it to 2.5e-10). Below it any two ways of writing a mechanism agree; a
// shortcut off by 1e-8 (an axis taken for a coordinate axis) or a threshold
// in absolute units is above it.
constexpr double kRoundOff = 1e-10, kRoundOffThroughExtensions = 1e-9;

// A test case: a scene, how long to run it, its round-off.
struct Case {
  std::string name;
  double duration;
  std::function<Scene()> load;
  double round_off = kRoundOff;
};
Case asset(const char* name, double duration, double round_off = kRoundOff) {
  return {name, duration, [=] { return test::scene(name); }, round_off};
}

// The Stewart platform coasting in pure yaw into the neighbourhood of its
// type-2 singularity (the hard scene below): the leg rates of a yaw rate of
// 4 rad/s, strokes ignored; the independent joints adaptive or the actuated ones.
Scene stewart_yaw(bool adaptive) {
  Scene s = load_scene(test::data_path("stewart-spin"));
  s.name = "stewart-yaw";
  s.solver.adaptive_partition = adaptive;
  s.limits = Policy::Ignore;
  s.initial.actuated_velocities.assign(6, 0.0);
  Simulator<6> at_rest(s);
  const Eigen::Matrix<double, 6, 1> yaw = (Eigen::Matrix<double, 6, 1>() << 0, 0, 0, 0, 0, 4.0).finished();
  const Eigen::Matrix<double, 6, 1> qd = at_rest.data().G_ua * yaw;
  s.initial.actuated_velocities.assign(qd.data(), qd.data() + 6);
  return s;
}

// shoulder-coast switches its independent joints through three full
// extensions; stewart-spin turns every leg fast in 3-D, stewart-yaw nears a
// type-2 singularity; the track scenes hold the mechanisms under gravity and PD.
const std::vector<Case> kPlanar = {asset("shoulder-coast", 5.0, kRoundOffThroughExtensions), asset("shoulder-track", 1.0), asset("rpr-track", 1.0)};
const std::vector<Case> kSpatial = {{"stewart-spin", 0.2, [] { return load_scene(test::data_path("stewart-spin")); }},
                                    {"stewart-yaw", 0.6, [] { return stewart_yaw(true); }},
                                    {"stewart-yaw, actuated partition", 0.3, [] { return stewart_yaw(false); }},
                                    asset("stewart-track", 0.5),
                                    asset("hexapod-track", 0.5)};

// Runs the original and the transformed scene and expects the same motion,
// its independent joints switched as often.
void expect_invariant(const Case& c, const std::function<Transformed(const Scene&)>& transform) {
  const Scene original = c.load();
  const Transformed t = transform(original);
  const Run a = record(original, c.duration), b = record(t.scene, c.duration * t.map.time);
  ASSERT_EQ(a.error, "") << c.name;
  ASSERT_EQ(b.error, "") << c.name << " transformed";
  ASSERT_EQ(a.samples.size(), b.samples.size()) << c.name;
  const Deviation d = deviation(original, a, b, t.map);
  EXPECT_EQ(a.switches, b.switches) << c.name << ": partition switches";
  EXPECT_LE(d.worst(), c.round_off) << c.name << " (chain pack " << a.pack << " / " << b.pack << ", partition switches "
                                  << a.switches << " / " << b.switches << "): " << d;
}

// [3] ---------------------------------------------------------------------

// The model with every shortcut flag cleared: the general products only.
template <int N>
Model<N> without_shortcuts(Model<N> m) {
  for (ChainModel<N>& c : m.chains) {
    for (JointModel& j : c.joints) {
      j.R0_identity = j.R0_permutation = j.t0_zero = false;
      j.t0_axis = j.axis_index = -1;
    }
    c.R_end_identity = false;
    for (BodyModel& b : c.bodies) b.inertia_diagonal = false;
  }
  return m;
}

// Chain frames, [rG_phi^u], H, [rI*] and rC of every chain, with the model's
// shortcuts and without, at random joint coordinates: the shortcuts are
// exact, so the two agree to the last bits.
template <int N>
double shortcut_gap(const MechanismDesc& desc) {
  const Model<N> fast = build_model<N>(desc), general = without_shortcuts(fast);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  double gap = 0.0;
  for (int trial = 0; trial < 20; ++trial)
    for (int r = 0; r < N; ++r) {
      Eigen::Matrix<double, N, 1> q, qd;
      for (int j = 0; j < N; ++j) q[j] = u(rng), qd[j] = u(rng);
      ChainFrames<double, N> fa, fb;
      ChainMotion<double, N> ma, mb;
      Eigen::Matrix<double, N, N> Ja, Jb, Ma, Mb;
      Eigen::Matrix<double, N, 1> Ha, Hb, Ca, Cb;
      const Vec3<double> g(0.3, -9.81, 1.2);
      chain_frames<double, N>(fast.chains[r], q, fa);
      chain_frames<double, N>(general.chains[r], q, fb);
      chain_jacobian(fast.chains[r], fa, ma, Ja);
      chain_jacobian(general.chains[r], fb, mb, Jb);
      chain_velocity(fa, qd, ma, Ha);
      chain_velocity(fb, qd, mb, Hb);
      chain_dynamics<double, N>(fast.chains[r], fa, ma, g, Ma, Ca);
      chain_dynamics<double, N>(general.chains[r], fb, mb, g, Mb, Cb);
      auto note = [&](const auto& x, const auto& y) {
        gap = std::max(gap, (x - y).cwiseAbs().maxCoeff() / std::max(1.0, y.cwiseAbs().maxCoeff()));
      };
      note(fa.R_P, fb.R_P);
      note(fa.o_P, fb.o_P);
      note(Ja, Jb);
      note(Ha, Hb);
      note(Ma, Mb);
      note(Ca, Cb);
    }
  return gap;
}

// Each datum a shortcut is taken from, put a hair's breadth off its special
// form, closer than a tolerant test (Eigen's 1e-12) would see: an axis
// (1, 1e-8, 0), whose first component is still exactly 1; a zero of a joint
// offset, of a rotation, of a platform frame and of an inertia made 1e-13 of
// its neighbours. No shortcut may be taken for them.
void nudge(MechanismDesc& m) {
  auto first_zero = [](auto&& x, double size) {
    for (int k = 0; k < x.size(); ++k)
      if (x(k) == 0.0) {
        x(k) = 1e-13 * size;
        return;
      }
  };
  for (ChainDesc& c : m.chains) {
    for (JointDesc& j : c.joints) {
      for (int k = 0; k < 3; ++k)
        if (std::abs(j.axis[k]) == 1.0) j.axis[(k + 1) % 3] = 1e-8;
      first_zero(j.origin.p, std::max(1e-3, j.origin.p.norm()));
      first_zero(j.origin.R.reshaped(), 1.0);
    }
    first_zero(c.platform_frame.p, std::max(1e-3, c.platform_frame.p.norm()));
    first_zero(c.platform_frame.R.reshaped(), 1.0);
    for (BodyDesc& b : c.bodies) b.inertia(0, 1) = b.inertia(1, 0) = 1e-13 * b.inertia.diagonal().maxCoeff();
  }
}

TEST(Shortcuts, HoldExactlyForTheDataTheyAreTakenFor) {
  for (const char* name : {"shoulder-track", "rpr-track"}) {
    MechanismDesc m = test::scene(name).mechanism;
    EXPECT_LE(shortcut_gap<3>(m), 1e-15) << name;
    nudge(m);
    EXPECT_LE(shortcut_gap<3>(m), 1e-15) << name << ", nudged";
  }
  for (const char* name : {"stewart-track", "hexapod-track"}) {
    MechanismDesc m = test::scene(name).mechanism;
    EXPECT_LE(shortcut_gap<6>(m), 1e-15) << name;
    nudge(m);
    EXPECT_LE(shortcut_gap<6>(m), 1e-15) << name << ", nudged";
  }
}

// A coordinate axis is one only when its other components are exactly zero.
TEST(Shortcuts, AnAxisNearACoordinateAxisIsNotThatAxis) {
  MechanismDesc m = test::scene("stewart-track").mechanism;
  m.chains[0].joints[3].axis = Eigen::Vector3d(1.0, 1e-8, 0.0);
  const Model<6> model = build_model<6>(m);
  EXPECT_EQ(model.chains[0].joints[3].axis_index, -1);
  EXPECT_EQ(model.chains[1].joints[3].axis_index, 0);
  // the chains are no longer alike: no pack shares chain 1's axis with chain 0
  EXPECT_EQ(build_model<6>(m, pack_kernels<6>(widest_pack_isa())).pack, nullptr);
}

// [4] ---------------------------------------------------------------------

std::vector<Case> all_cases() {
  std::vector<Case> v = kPlanar;
  v.insert(v.end(), kSpatial.begin(), kSpatial.end());
  return v;
}

TEST(Invariance, RotationAndTranslation) {
  // planar: about z and in the plane; spatial: any rotation, any translation
  const Pose planar{rotation(0.7, Eigen::Vector3d::UnitZ()), Eigen::Vector3d(0.31, -1.7, 0.0)};
  const Pose spatial{rotation(2.1, Eigen::Vector3d(0.3, -0.5, 0.8)), Eigen::Vector3d(-0.4, 2.3, 1.1)};
  for (const Case& c : kPlanar) expect_invariant(c, [&](const Scene& s) { return moved(s, planar); });
  for (const Case& c : kSpatial) expect_invariant(c, [&](const Scene& s) { return moved(s, spatial); });
}

TEST(Invariance, Mirror) {
  const Eigen::Matrix3d M = Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal();  // y -> -y keeps the plane
  for (const Case& c : all_cases()) expect_invariant(c, [&](const Scene& s) { return mirrored(s, M); });
}

// The mirror with its revolute axes M a: every angle flips sign.
TEST(Invariance, MirrorWithAnglesFlipped) {
  const Eigen::Matrix3d M = Eigen::Vector3d(-1.0, 1.0, 1.0).asDiagonal();
  for (const Case& c : all_cases())
    expect_invariant(c, [&](const Scene& s) {
      Transformed t = mirrored(s, M);
      for (int r = 0; r < dof(s); ++r)
        for (int j = 0; j < dof(s); ++j)
          if (s.mechanism.chains[r].joints[j].type == JointType::Revolute) recoordinate(t.scene, t.map, r, j, -1.0, 0.0);
      return t;
    });
}

TEST(Invariance, ReversedAxes) {
  for (const Case& c : all_cases())
    expect_invariant(c, [](const Scene& s) {
      Transformed t{s, {}};
      // every joint of chain 1, the actuated one of every chain
      for (int j = 0; j < dof(s); ++j) recoordinate(t.scene, t.map, 1, j, -1.0, 0.0);
      for (int r = 0; r < dof(s); ++r)
        if (r != 1) recoordinate(t.scene, t.map, r, s.mechanism.chains[r].actuated_index(), -1.0, 0.0);
      return t;
    });
}

TEST(Invariance, ChainOrder) {
  for (const Case& c : kPlanar) expect_invariant(c, [](const Scene& s) { return permuted(s, {2, 0, 1}); });
  for (const Case& c : kSpatial) expect_invariant(c, [](const Scene& s) { return permuted(s, {3, 5, 0, 4, 1, 2}); });
}

// A joint's zero moved, every chain's link frames re-expressed (about the
// plane's normal for a planar mechanism, which keeps its axes on z).
TEST(Invariance, ReexpressedFrames) {
  for (const Case& c : all_cases())
    expect_invariant(c, [](const Scene& s) {
      Transformed t{s, {}};
      const int n = dof(s);
      const bool planar = s.mechanism.task == TaskSpace::Planar;
      for (int r = 0; r < n; ++r)
        for (int j = 0; j < n; ++j) {
          recoordinate(t.scene, t.map, r, j, 1.0, 0.05 * (j + 1));
          const JointDesc& jd = t.scene.mechanism.chains[r].joints[j];
          const Eigen::Vector3d turn_axis = planar ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d(0.2, 1.0, -0.4);
          const Eigen::Vector3d along = jd.type == JointType::Revolute ? Eigen::Vector3d(jd.axis * (planar ? 0.0 : 0.03))
                                                                       : Eigen::Vector3d(0.02, -0.01, planar ? 0.0 : 0.03);
          reexpress_link(t.scene, r, j, {rotation(0.4 + 0.1 * j, turn_axis), along});
        }
      return t;
    });
}

// Issue 18 item 3: a link frame turned by 1e-8 writes its joint's axis
// (-1e-8, 0, 1) or (1, 0, 1e-8); run as that axis, the motion is the
// original's. Taken for the coordinate axis it is off by about 1e-8 times the
// joint angle.
TEST(Invariance, AxesAHairOffACoordinateAxis) {
  for (const Case& c : all_cases())
    expect_invariant(c, [](const Scene& s) {
      Transformed t{s, {}};
      const int n = dof(s);
      const Eigen::Vector3d tilt = s.mechanism.task == TaskSpace::Planar ? Eigen::Vector3d::UnitY()
                                                                           : Eigen::Vector3d(0.0, 1.0, 1.0);
      for (int r = 0; r < n; ++r)
        for (int j = 0; j < n; ++j) reexpress_link(t.scene, r, j, {rotation(1e-8, tilt), Eigen::Vector3d::Zero()});
      return t;
    });
}

// Lengths x k for k in 0.01 .. 1000: positions x k, energies x k^2, the same angles.
TEST(Invariance, UnitOfLength) {
  for (double k : {0.01, 0.1, 10.0, 100.0, 1000.0})
    for (const Case& c : all_cases()) {
      SCOPED_TRACE("lengths x " + std::to_string(k));
      expect_invariant(c, [k](const Scene& s) { return scaled(s, k); });
    }
}

// Lengths x 100 and times x 10 (the coast), lengths x 30, times x 0.1:
// velocities x s / T, energies x (s / T)^2, the same angles.
TEST(Invariance, UnitsOfLengthAndTime) {
  for (const auto& [k, T] : {std::pair{100.0, 10.0}, std::pair{30.0, 1.0}, std::pair{1.0, 0.1}})
    for (const Case& c : all_cases()) {
      SCOPED_TRACE("lengths x " + std::to_string(k) + ", times x " + std::to_string(T));
      expect_invariant(c, [k = k, T = T](const Scene& s) { return scaled(s, k, T); });
    }
}

// The tests above once more in a process that runs one chain at a time.
TEST(Invariance, HoldsOneChainAtATime) {
  const char* simd = std::getenv("LOOPSIM_SIMD");
  if (simd && std::string(simd) == "off") GTEST_SKIP() << "this process already runs without the chain pack";
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const test::ShellResult r =
      test::shell("LOOPSIM_SIMD=off '" + self + "' --gtest_filter='Invariance.*-Invariance.HoldsOneChainAtATime'");
  EXPECT_EQ(r.code, 0) << r.out;
}

}  // namespace
}  // namespace loopsim

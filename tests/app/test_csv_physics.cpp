// The trajectory CSV of `loopsim simulate`, read back and checked against
// physics rather than against the writer: only the written columns, the
// mechanism's geometry, masses and inertias (the mechanism file, through its
// loader) and the scene's gravity are used.
//
// - every body's velocity against the central difference of its position,
//   the platform's angular velocity against its quaternion's derivative
//   (w = 2 qdot q^-1, world frame), the links' against the derivative of
//   their orientation, reconstructed from the geometry (Stewart leg: the
//   universal joint's axes; shoulder link: its angle in the plane);
// - the body positions against the geometry (the links lie on their joints,
//   the chains end where the platform has its attachment points);
// - the energy recomputed from the body columns, sum 1/2 m v^2 + 1/2 w^T R I
//   R^T w - m g.x, against the energy column, and its change over each step
//   against the actuator work of that step, tau_k . (q_{k+1} - q_k) (the effort
//   of row k is held from t_k to t_{k+1});
// - q_a from the body positions (Stewart: leg length |P_i - B_i|; shoulder:
//   the proximal link's angle about its base joint), qd_a from the body
//   velocities and against the central difference of q_a;
// - the numbers: every cell is the %.17g form of the double it parses to
//   (6-digit output fails), and two runs write identical files.
//
// Central differences are taken over one step, (x_{k+1} - x_k) / h against
// (v_k + v_{k+1}) / 2: the effort is constant within a step, so the motion is
// smooth there and the error is h^2/12 |x'''| (the acceleration jumps at the
// control instants, which a difference across them would see as O(h) error).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

#include <Eigen/Geometry>

#include "fixtures.hpp"
#include "run_loopsim.hpp"
#include "sim/io/mechanism_io.hpp"

namespace loopsim {
namespace {

namespace fs = std::filesystem;

// [SECTION] reading the CSV -------------------------------------------------------------

struct Csv {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  std::vector<std::vector<std::string>> cells;
  std::map<std::string, int> index;
  int col(const std::string& name) const {
    const auto it = index.find(name);
    if (it == index.end()) throw std::runtime_error("no column " + name);
    return it->second;
  }
  double at(size_t row, const std::string& name) const { return rows[row][col(name)]; }
  Eigen::Vector3d vec(size_t row, const std::string& body, const char* a, const char* b, const char* c) const {
    return {at(row, body + "." + a), at(row, body + "." + b), at(row, body + "." + c)};
  }
  Eigen::Vector3d x(size_t k, const std::string& b) const { return vec(k, b, "x", "y", "z"); }
  Eigen::Vector3d v(size_t k, const std::string& b) const { return vec(k, b, "vx", "vy", "vz"); }
  Eigen::Vector3d w(size_t k, const std::string& b) const { return vec(k, b, "wx", "wy", "wz"); }
  Eigen::Quaterniond q(size_t k, const std::string& b) const {
    return {at(k, b + ".qw"), at(k, b + ".qx"), at(k, b + ".qy"), at(k, b + ".qz")};
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, ',')) out.push_back(c);
  return out;
}

Csv read_csv(const fs::path& p) {
  Csv csv;
  std::stringstream in(test::slurp(p));
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(p.string() + ": empty");
  csv.names = split(line);
  for (size_t i = 0; i < csv.names.size(); ++i) csv.index[csv.names[i]] = static_cast<int>(i);
  while (std::getline(in, line)) {
    std::vector<std::string> cells = split(line);
    if (cells.size() != csv.names.size()) throw std::runtime_error(p.string() + ": a row with another column count");
    std::vector<double> row;
    for (const std::string& c : cells) {
      char* end = nullptr;
      row.push_back(std::strtod(c.c_str(), &end));
      if (end != c.c_str() + c.size()) throw std::runtime_error(p.string() + ": not a number: '" + c + "'");
    }
    csv.rows.push_back(std::move(row));
    csv.cells.push_back(std::move(cells));
  }
  return csv;
}

// Runs simulate on a reference scene, every step written; once per scene and process.
const Csv& simulated(const std::string& scene, const std::string& duration, const std::string& tag = "a") {
  static std::map<std::string, Csv> cache;
  const std::string key = scene + "/" + duration + "/" + tag;
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const fs::path dir = fs::temp_directory_path() / ("loopsim_csvphys_" + std::to_string(getpid()) + "_" + tag);
  fs::create_directories(dir);
  const fs::path out = dir / (scene + ".csv");
  const test::RunResult r = test::run_loopsim(
      {"simulate", test::scene_path(scene), "--duration", duration, "--every", "1", "--out", out.string()}, dir);
  if (r.code != 0) throw std::runtime_error("simulate " + scene + " failed: " + r.err);
  Csv csv = read_csv(out);
  fs::remove_all(dir);
  return cache.emplace(key, std::move(csv)).first->second;
}

// [SECTION] the mechanism's geometry ------------------------------------------------------

double wrap(double a) { return std::remainder(a, 2.0 * M_PI); }

// The chain's last link frame origin in the platform frame (platform_frame:
// last link -> platform).
Eigen::Vector3d attachment_in_platform(const ChainDesc& c) {
  return -c.platform_frame.R.transpose() * c.platform_frame.p;
}

struct Body {
  std::string name;
  const BodyDesc* desc = nullptr;
};

// What the test reconstructs at one row: every body's orientation, and q_a.
struct Reconstruction {
  std::vector<Eigen::Matrix3d> R;  // per body, in CSV order
  std::vector<double> q_a;
  double geometry_gap = 0.0;       // largest mismatch of a body position with the geometry, m
};

class Mechanism {
 public:
  explicit Mechanism(const std::string& scene_name) : scene_(test::scene(scene_name)) {
    const MechanismDesc& m = scene_.mechanism;
    bodies_.push_back({m.platform.name, &m.platform});
    for (const ChainDesc& c : m.chains)
      for (const BodyDesc& b : c.bodies) bodies_.push_back({b.name, &b});
  }
  const std::vector<Body>& bodies() const { return bodies_; }
  const MechanismDesc& desc() const { return scene_.mechanism; }
  const Eigen::Vector3d& gravity() const { return scene_.gravity; }
  int n() const { return static_cast<int>(desc().chains.size()); }

  // The platform frame: orientation from the quaternion, origin from the COM.
  void platform(const Csv& csv, size_t k, Eigen::Matrix3d& R, Eigen::Vector3d& o) const {
    R = csv.q(k, desc().platform.name).normalized().toRotationMatrix();
    o = csv.x(k, desc().platform.name) - R * desc().platform.com;
  }

  Reconstruction reconstruct(const Csv& csv, size_t k) const {
    return desc().task == TaskSpace::Spatial ? stewart(csv, k) : shoulder(csv, k);
  }

  // Energy from the written body columns and the reconstructed orientations.
  double energy(const Csv& csv, size_t k, const Reconstruction& rec) const {
    double e = 0.0;
    for (size_t b = 0; b < bodies_.size(); ++b) {
      const BodyDesc& d = *bodies_[b].desc;
      const Eigen::Vector3d x = csv.x(k, d.name), v = csv.v(k, d.name), w = csv.w(k, d.name);
      const Eigen::Matrix3d I = rec.R[b] * d.inertia * rec.R[b].transpose();
      e += 0.5 * d.mass * v.squaredNorm() + 0.5 * w.dot(I * w) - d.mass * gravity().dot(x);
    }
    return e;
  }

  // qd_a from the body velocities: the leg's extension rate, the proximal link's rate.
  std::vector<double> qd_a(const Csv& csv, size_t k) const {
    std::vector<double> out;
    const MechanismDesc& m = desc();
    Eigen::Matrix3d RP;
    Eigen::Vector3d oP;
    platform(csv, k, RP, oP);
    const Eigen::Vector3d xP = csv.x(k, m.platform.name), vP = csv.v(k, m.platform.name), wP = csv.w(k, m.platform.name);
    for (const ChainDesc& c : m.chains) {
      if (m.task == TaskSpace::Spatial) {
        const Eigen::Vector3d B = c.joints[0].origin.p, P = oP + RP * attachment_in_platform(c);
        const Eigen::Vector3d vAttach = vP + wP.cross(P - xP);
        out.push_back((P - B).normalized().dot(vAttach));
      } else {
        out.push_back(csv.w(k, c.bodies[0].name).z());
      }
    }
    return out;
  }

 private:
  // 6-UPS: universal joint at B (u1 fixed in the base, u2 perpendicular to it
  // and to the leg), slider along the leg, spherical joint at P. The lower
  // and upper leg turn with the u2 link; its frame follows from the leg axis e
  // and u2's axis a2 = +-(a1 x e) / |a1 x e|, the sign that of the zero pose.
  Reconstruction stewart(const Csv& csv, size_t k) const {
    const MechanismDesc& m = desc();
    Reconstruction rec;
    Eigen::Matrix3d RP;
    Eigen::Vector3d oP;
    platform(csv, k, RP, oP);
    rec.R.push_back(RP);
    for (const ChainDesc& c : m.chains) {
      const JointDesc &u1 = c.joints[0], &u2 = c.joints[1], &sl = c.joints[2];
      const Eigen::Vector3d B = u1.origin.p, P = oP + RP * attachment_in_platform(c);
      const double L = (P - B).norm();
      const Eigen::Vector3d e = (P - B) / L;
      const Eigen::Vector3d a1 = u1.origin.R * u1.axis;
      // in the u2 link frame: u2's axis and the slider's direction
      const Eigen::Vector3d z_l = u2.axis, x_l = sl.origin.R * sl.axis;
      const Eigen::Matrix3d R0 = u1.origin.R * u2.origin.R;  // the u2 link at zero angles
      const double sign = (R0 * z_l).dot(a1.cross(R0 * x_l)) > 0 ? 1.0 : -1.0;
      const Eigen::Vector3d a2 = sign * a1.cross(e).normalized();
      Eigen::Matrix3d world, local;
      world << e, a2, e.cross(a2);
      local << x_l, z_l, x_l.cross(z_l);
      const Eigen::Matrix3d R = world * local.transpose();
      rec.q_a.push_back(L);
      // the bodies: the lower one on the u2 link at B, the upper one on the slider link at B + L e
      for (const BodyDesc& b : c.bodies) {
        const Eigen::Vector3d origin = b.link == 1 ? B : B + L * e;
        rec.geometry_gap = std::max(rec.geometry_gap, (csv.x(k, b.name) - (origin + R * b.com)).norm());
        rec.R.push_back(R);
      }
    }
    return rec;
  }

  // Planar 3-RRR: base joint at B (actuated), elbow, wrist; every link turns
  // about z by its absolute angle, found from its COM about its joint.
  Reconstruction shoulder(const Csv& csv, size_t k) const {
    const MechanismDesc& m = desc();
    Reconstruction rec;
    Eigen::Matrix3d RP;
    Eigen::Vector3d oP;
    platform(csv, k, RP, oP);
    rec.R.push_back(RP);
    for (const ChainDesc& c : m.chains) {
      Eigen::Vector3d joint = c.joints[0].origin.p;
      double yaw_origin = 0.0;  // the joint frames' own rotation about z, accumulated
      Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
      for (size_t bi = 0; bi < c.bodies.size(); ++bi) {
        const BodyDesc& b = c.bodies[bi];
        const JointDesc& j = c.joints[b.link];
        if (b.link > 0) joint += R * j.origin.p;  // the next joint on the previous link
        yaw_origin = std::atan2(j.origin.R(1, 0), j.origin.R(0, 0));
        const Eigen::Vector3d d = csv.x(k, b.name) - joint;
        const double angle = std::atan2(d.y(), d.x()) - std::atan2(b.com.y(), b.com.x());
        R = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        if (b.link == c.actuated_index()) rec.q_a.push_back(wrap(angle - yaw_origin));
        rec.R.push_back(R);
      }
      // the wrist, at the end of the distal link, is where the platform has this chain's attachment
      const Eigen::Vector3d wrist = joint + R * c.joints[2].origin.p;
      rec.geometry_gap = std::max(rec.geometry_gap, (wrist - (oP + RP * attachment_in_platform(c))).norm());
    }
    return rec;
  }

  Scene scene_;
  std::vector<Body> bodies_;
};

// The mechanism files are of the kind the reconstruction assumes.
void check_assumptions(const Mechanism& mech) {
  const MechanismDesc& m = mech.desc();
  for (const ChainDesc& c : m.chains) {
    if (m.task == TaskSpace::Spatial) {
      ASSERT_EQ(c.joints.size(), 6u);
      ASSERT_EQ(c.actuated_index(), 2) << "the slider is actuated";
      ASSERT_EQ(c.joints[2].type, JointType::Prismatic);
      for (size_t j = 1; j < c.joints.size(); ++j) ASSERT_LT(c.joints[j].origin.p.norm(), 1e-15) << "U and S at points";
      ASSERT_LT(std::abs(c.joints[1].axis.dot(c.joints[2].origin.R * c.joints[2].axis)), 1e-15);
      for (const BodyDesc& b : c.bodies) ASSERT_TRUE(b.link == 1 || b.link == 2) << b.name;
    } else {
      ASSERT_EQ(c.joints.size(), 3u);
      ASSERT_EQ(c.actuated_index(), 0) << "the base joint is actuated";
      ASSERT_EQ(c.bodies.size(), 2u);
      for (size_t bi = 0; bi < 2; ++bi) {
        ASSERT_EQ(c.bodies[bi].link, static_cast<int>(bi));
        ASSERT_GT(c.bodies[bi].com.head<2>().norm(), 0.01) << "the COM is off the joint: its angle is defined";
      }
      for (const JointDesc& j : c.joints) ASSERT_LT((j.axis - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
    }
  }
}

struct Scenario {
  const char* scene;
  const char* duration;
};

class CsvPhysics : public ::testing::TestWithParam<Scenario> {
 protected:
  void SetUp() override {
    mech_ = std::make_unique<Mechanism>(GetParam().scene);
    check_assumptions(*mech_);
    csv_ = &simulated(GetParam().scene, GetParam().duration);
    ASSERT_GT(csv_->rows.size(), 100u);
    h_ = csv_->rows[1][0] - csv_->rows[0][0];
    ASSERT_GT(h_, 0.0);
    for (size_t k = 0; k < csv_->rows.size(); ++k) recs_.push_back(mech_->reconstruct(*csv_, k));
  }
  std::unique_ptr<Mechanism> mech_;
  const Csv* csv_ = nullptr;
  double h_ = 0.0;
  std::vector<Reconstruction> recs_;
  size_t n_rows() const { return csv_->rows.size(); }
  std::string qa(int i) const { return "q_a" + std::to_string(i); }
  std::string qda(int i) const { return "qd_a" + std::to_string(i); }
  std::string taua(int i) const { return "tau_a" + std::to_string(i); }
};

// One-step central differences: (x_{k+1} - x_k) / h against (xd_k + xd_{k+1}) / 2.
// Within a step the effort is held, the motion is smooth and the difference
// is h^2/12 |x'''(xi)|. The bound of row k takes |x'''| from the third
// differences of x alone (never from the rates under test): twice their
// largest value within 5 steps, plus a tenth of their largest value in the
// run, plus round-off. The share of the run's largest is there because a
// third difference is an average over three steps, and under a held effort
// the jerk within a step can exceed that average (the next control update
// takes part of it back: stewart-track's platform quaternion shows a steady
// 1.9e-7 1/s at t = 0.42 s where its third differences say 1.2e-7; halving
// dt quarters it, so it is truncation). Swapped or wrong columns are off by
// the rates themselves.
struct DiffCheck {
  double worst = 0.0;  // largest |difference - mean rate|
  double ratio = 0.0;  // largest |difference - mean rate| / bound
  double scale = 0.0;  // largest |rate|
  double bound_at_worst = 0.0;
  size_t at = 0;       // step of the largest ratio
};

DiffCheck trapezoid(const std::vector<Eigen::VectorXd>& x, const std::vector<Eigen::VectorXd>& xd, double h) {
  DiffCheck c;
  const size_t n = x.size();
  double xmax = 0.0;
  for (const Eigen::VectorXd& v : x) xmax = std::max(xmax, v.lpNorm<Eigen::Infinity>());
  std::vector<double> jerk(n >= 4 ? n - 3 : 0);
  for (size_t j = 0; j + 3 < n; ++j)
    jerk[j] = (x[j + 3] - 3.0 * x[j + 2] + 3.0 * x[j + 1] - x[j]).lpNorm<Eigen::Infinity>() / (h * h * h);
  const double J_run = jerk.empty() ? 0.0 : *std::max_element(jerk.begin(), jerk.end());
  for (size_t k = 0; k + 1 < n; ++k) {
    double J = 0.0;  // windows j .. j+3 within 5 steps of the step k -> k+1 (|x'''| may pass 0 there)
    for (size_t j = k >= 5 ? k - 5 : 0; j <= k + 2 && j < jerk.size(); ++j) J = std::max(J, jerk[j]);
    const double bound =
        h * h / 12.0 * (2.0 * J + 0.1 * J_run) + 64.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, xmax) / h;
    const Eigen::VectorXd mean = 0.5 * (xd[k] + xd[k + 1]);
    const double err = ((x[k + 1] - x[k]) / h - mean).lpNorm<Eigen::Infinity>();
    c.scale = std::max(c.scale, mean.lpNorm<Eigen::Infinity>());
    c.worst = std::max(c.worst, err);
    if (err / bound > c.ratio) c.ratio = err / bound, c.at = k, c.bound_at_worst = bound;
  }
  return c;
}

void expect_derivative(const DiffCheck& c, const std::string& what, const Csv& csv, const char* unit) {
  EXPECT_LT(c.ratio, 1.0) << what << ": at t = " << csv.rows[c.at][0] << " the difference is off by "
                          << c.ratio * c.bound_at_worst << " " << unit << ", bound " << c.bound_at_worst;
  EXPECT_GT(c.scale, 1e-3) << what << " moves (the check sees something)";
  std::printf("  %-16s |diff - rate| <= %.2e %s (at most %.2f of its bound, at t = %.3f s; rates up to %.3g)\n",
              what.c_str(), c.worst, unit, c.ratio, csv.rows[c.at][0], c.scale);
}

TEST_P(CsvPhysics, BodyVelocitiesAreTheDerivativesOfThePositions) {
  const Csv& c = *csv_;
  for (const Body& b : mech_->bodies()) {
    std::vector<Eigen::VectorXd> x, v;
    for (size_t k = 0; k < n_rows(); ++k) {
      x.emplace_back(c.x(k, b.name));
      v.emplace_back(c.v(k, b.name));
    }
    expect_derivative(trapezoid(x, v, h_), b.name, c, "m/s");
  }
}

// The platform: qdot = 1/2 w q (w = 2 qdot q^-1, world frame) on the written
// quaternion; the links: Rdot = [w]x R on their reconstructed orientation.
TEST_P(CsvPhysics, AngularVelocitiesAreTheDerivativesOfTheOrientations) {
  const Csv& c = *csv_;
  const std::vector<Body>& bodies = mech_->bodies();
  {
    const std::string P = bodies[0].name;
    std::vector<Eigen::VectorXd> q, qdot;
    Eigen::Quaterniond prev = c.q(0, P);
    for (size_t k = 0; k < n_rows(); ++k) {
      Eigen::Quaterniond qk = c.q(k, P);
      if (qk.coeffs().dot(prev.coeffs()) < 0) qk.coeffs() = -qk.coeffs();  // q and -q: one continuous branch
      prev = qk;
      const Eigen::Vector3d w = c.w(k, P);
      const Eigen::Quaterniond wq(0.0, w.x(), w.y(), w.z());
      q.emplace_back(Eigen::Vector4d(qk.coeffs()));
      qdot.emplace_back(Eigen::Vector4d(0.5 * (wq * qk).coeffs()));
    }
    expect_derivative(trapezoid(q, qdot, h_), P + ".q", c, "1/s");
  }
  for (size_t b = 1; b < bodies.size(); ++b) {
    std::vector<Eigen::VectorXd> r, rdot;
    for (size_t k = 0; k < n_rows(); ++k) {
      const Eigen::Matrix3d& R = recs_[k].R[b];
      const Eigen::Vector3d w = c.w(k, bodies[b].name);
      Eigen::Matrix3d Rd;
      for (int i = 0; i < 3; ++i) Rd.col(i) = w.cross(R.col(i));
      r.emplace_back(Eigen::Map<const Eigen::Matrix<double, 9, 1>>(R.data()));
      rdot.emplace_back(Eigen::Map<const Eigen::Matrix<double, 9, 1>>(Rd.data()));
    }
    expect_derivative(trapezoid(r, rdot, h_), bodies[b].name + ".R", c, "1/s");
  }
}

TEST_P(CsvPhysics, BodiesLieOnTheirJointsAndTheChainsMeetThePlatform) {
  double worst = 0.0;
  for (const Reconstruction& r : recs_) worst = std::max(worst, r.geometry_gap);
  EXPECT_LT(worst, 1e-9);
  std::printf("  body positions against the geometry: %.2e m\n", worst);
}

TEST_P(CsvPhysics, EnergyColumnIsTheBodiesEnergy) {
  const Csv& c = *csv_;
  double worst = 0.0, scale = 0.0;
  for (size_t k = 0; k < n_rows(); ++k) {
    const double e = mech_->energy(c, k, recs_[k]);
    worst = std::max(worst, std::abs(e - c.at(k, "energy")));
    scale = std::max(scale, std::abs(e));
  }
  EXPECT_GT(scale, 0.01) << "there is energy to compare";
  EXPECT_LT(worst, 1e-12 * std::max(1.0, scale));
  std::printf("  |energy - sum of the bodies' energies| <= %.2e J (energy up to %.4g J)\n", worst, scale);
}

// With the effort held over a step, the actuator work of step k is exactly
// tau_k . (q_{k+1} - q_k): the energy recomputed from the bodies changes by
// that, up to the integration error of the step (bound: 1e-9 J + 1e-6 of the
// step's work; rk4 at 1 ms stays below 7e-8 of it in the start transient of
// stewart-track). Were row k the effort applied over the step before t_k,
// the miss would be (tau_{k+1} - tau_k) . dq: 0.5 J at the start, 1e-6 J late.
TEST_P(CsvPhysics, EnergyChangesByTheActuatorWorkOfEachStep) {
  const Csv& c = *csv_;
  const int n = mech_->n();
  double worst = 0.0, largest_work = 0.0, ratio = 0.0, worst_at = 0.0;
  size_t at = 0;
  double prev = mech_->energy(c, 0, recs_[0]);
  for (size_t k = 0; k + 1 < n_rows(); ++k) {
    const double next = mech_->energy(c, k + 1, recs_[k + 1]);
    double work = 0.0;
    for (int i = 0; i < n; ++i) work += c.at(k, taua(i)) * (c.at(k + 1, qa(i)) - c.at(k, qa(i)));
    const double err = std::abs(next - prev - work);
    largest_work = std::max(largest_work, std::abs(work));
    worst = std::max(worst, err);
    const double bound = 1e-9 + 1e-6 * std::abs(work);
    if (err / bound > ratio) ratio = err / bound, at = k, worst_at = err;
    prev = next;
  }
  EXPECT_LT(ratio, 1.0) << "at t = " << c.rows[at][0] << " (row " << at << ") the energy change misses the work by "
                        << worst_at << " J";
  std::printf("  |dE - tau_k . dq| <= %.2e J per step (%.2f of its bound; work per step up to %.2e J)\n", worst, ratio,
              largest_work);
}

TEST_P(CsvPhysics, ActuatedCoordinatesFromTheBodyPositions) {
  const Csv& c = *csv_;
  double worst = 0.0;
  for (size_t k = 0; k < n_rows(); ++k)
    for (int i = 0; i < mech_->n(); ++i) {
      const double d = mech_->desc().task == TaskSpace::Planar ? wrap(c.at(k, qa(i)) - recs_[k].q_a[i])
                                                               : c.at(k, qa(i)) - recs_[k].q_a[i];
      worst = std::max(worst, std::abs(d));
    }
  EXPECT_LT(worst, 1e-9);
  std::printf("  |q_a - q_a(body positions)| <= %.2e\n", worst);
}

// qd_a: the rates of the actuated joints, whatever joints the integration
// uses as independent ones (shoulder-coast switches away from the actuated
// joints before its type-2 crossing at t = 3.978 s).
TEST_P(CsvPhysics, ActuatedRatesFromTheBodyVelocities) {
  const Csv& c = *csv_;
  double worst = 0.0;
  size_t at = 0;
  for (size_t k = 0; k < n_rows(); ++k) {
    const std::vector<double> qd = mech_->qd_a(c, k);
    for (int i = 0; i < mech_->n(); ++i) {
      const double err = std::abs(c.at(k, qda(i)) - qd[i]);
      if (err > worst) worst = err, at = k;
    }
  }
  EXPECT_LT(worst, 1e-9) << "first worst at t = " << c.rows[at][0];
  std::printf("  |qd_a - qd_a(body velocities)| <= %.2e (worst at t = %.4g s)\n", worst, c.rows[at][0]);
}

TEST_P(CsvPhysics, ActuatedRatesAreTheDerivativesOfTheActuatedCoordinates) {
  const Csv& c = *csv_;
  const int n = mech_->n();
  std::vector<Eigen::VectorXd> q, qd;
  Eigen::VectorXd unwrapped(n);
  for (size_t k = 0; k < n_rows(); ++k) {
    Eigen::VectorXd rate(n);
    for (int i = 0; i < n; ++i) {
      const double qi = c.at(k, qa(i));
      // angles: continued through +-pi
      const bool angle = mech_->desc().task == TaskSpace::Planar;
      unwrapped[i] = k == 0 || !angle ? qi : unwrapped[i] + wrap(qi - c.at(k - 1, qa(i)));
      rate[i] = c.at(k, qda(i));
    }
    q.push_back(unwrapped);
    qd.push_back(rate);
  }
  expect_derivative(trapezoid(q, qd, h_), "q_a", c, "m/s or rad/s");
}

INSTANTIATE_TEST_SUITE_P(ReferenceScenes, CsvPhysics,
                         ::testing::Values(Scenario{"stewart-track", "0.5"},
                                           // past its first partition switch (type-2 crossing at t = 3.978 s)
                                           Scenario{"shoulder-coast", "4.5"}),
                         [](const ::testing::TestParamInfo<Scenario>& i) {
                           std::string s = i.param.scene;
                           for (char& ch : s)
                             if (ch == '-') ch = '_';
                           return s;
                         });

// [SECTION] the numbers ------------------------------------------------------------------

// Every cell is the %.17g form of the double it parses to: nothing is lost on
// the way back (6 significant digits would print 0.123457 for a double that
// reads back as 0.12345700000000001), and two runs write identical files.
TEST(CsvNumbers, SeventeenSignificantDigitsAndReproducible) {
  for (const char* scene : {"stewart-track", "shoulder-coast"}) {
    const Csv& a = simulated(scene, "0.2", "first");
    const Csv& b = simulated(scene, "0.2", "second");
    ASSERT_EQ(a.cells, b.cells) << scene << ": two runs write the same file";
    long cells = 0, long_cells = 0;
    for (const auto& row : a.cells)
      for (const std::string& cell : row) {
        const double d = std::strtod(cell.c_str(), nullptr);
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.17g", d);
        ASSERT_EQ(cell, buf) << scene << ": not the 17-digit form of its own value";
        ++cells;
        size_t digits = 0;
        for (char ch : cell.substr(0, cell.find_first_of("eE")))
          if (std::isdigit(static_cast<unsigned char>(ch))) ++digits;
        if (digits >= 16) ++long_cells;
      }
    EXPECT_GT(long_cells, cells / 2) << scene << ": most values are not short decimals";
  }
}

}  // namespace
}  // namespace loopsim

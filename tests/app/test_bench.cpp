// loopsim bench --quick: the outputs are complete and well formed; the rk45
// runs are there, ok, and a tighter tolerance gives a smaller error.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "render/output/image.hpp"

namespace fs = std::filesystem;

namespace {

std::vector<std::string> split(const std::string& s, char c) {
  std::vector<std::string> out;
  std::string item;
  std::stringstream ss(s);
  while (std::getline(ss, item, c)) out.push_back(item);
  if (!s.empty() && s.back() == c) out.push_back("");
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// One run of the quick bench serves every check (each ctest test is a process).
fs::path* dir_ = nullptr;
int rc_ = -1;

const char* kScenarios[] = {"shoulder-track", "stewart-track", "shoulder-coast", "stewart-sway"};

void check_Succeeds() { EXPECT_EQ(rc_, 0) << slurp(dir_->string() + ".log"); }

// bench.csv's columns
enum Col {
  kScenario, kEngine, kMethod, kIntegrator, kProjection, kDt, kTol, kNs, kCost, kErrMax, kErrFinal, kClosure,
  kEnergy, kDefect, kRk45Steps, kRk45Rejected, kStatus, kCols
};

std::vector<std::vector<std::string>> read_rows() {
  std::ifstream f(*dir_ / "bench.csv");
  std::string line;
  std::getline(f, line);
  std::vector<std::vector<std::string>> out;
  while (std::getline(f, line)) out.push_back(split(line, ','));
  return out;
}

bool number(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == '\0';
}

void check_CsvIsCompleteAndWellFormed() {
  std::ifstream f(*dir_ / "bench.csv");
  ASSERT_TRUE(f) << "no bench.csv";
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line,
            "scenario,engine,method,integrator,projection,dt,tol,ns_per_step,cost_per_sim_s,err_pos_max,err_pos_final,"
            "closure_max,energy_err,defect_worst,rk45_steps,rk45_rejected,status");
  std::map<std::string, int> rows;
  std::set<std::string> configs;
  const std::set<std::string> statuses = {"ok", "diverged", "nan", "singular", "defect", "limit", "tol"};
  int ok = 0;
  while (std::getline(f, line)) {
    const std::vector<std::string> c = split(line, ',');
    ASSERT_EQ(c.size(), size_t(kCols)) << line;
    ++rows[c[kScenario]];
    configs.insert(c[0] + "/" + c[1] + "/" + c[2] + "/" + c[3] + "/" + c[4] + "/" + c[5] + "/" + c[6]);
    EXPECT_TRUE(statuses.count(c[kStatus])) << line;
    const bool ok_row = c[kStatus] == "ok", rk45 = c[kIntegrator] == "rk45", ode = c[kEngine] == "ode";
    for (int i = kDt; i < kStatus; ++i) {
      // rk45's tol and step counts are empty for the others; the ODE world has no step defect
      const bool empty = ((i == kTol || i == kRk45Steps || i == kRk45Rejected) && !rk45) || (i == kDefect && ode);
      if (empty) {
        EXPECT_EQ(c[i], "") << "column " << i << ": " << line;
        continue;
      }
      double v = 0;
      EXPECT_TRUE(number(c[i], v)) << "column " << i << ": " << line;
      if (ok_row) {
        EXPECT_TRUE(std::isfinite(v)) << line;
        EXPECT_GE(v, 0.0) << line;
      }
    }
    if (ok_row) {
      ++ok;
      EXPECT_GT(std::stod(c[kNs]), 0.0) << line;
      EXPECT_NEAR(std::stod(c[kCost]), std::stod(c[kNs]) * 1e-9 / std::stod(c[kDt]), 1e-3 * std::stod(c[kCost]))
          << line;
    }
  }
  // 3 methods x 3 integrators x 2 projections + 2 ODE steppers, 3 dt each;
  // heun and bs3 (ictm) x 2 projections; rk45 (ictm) with 2 tolerances x 2 projections at one dt
  for (const char* s : kScenarios) EXPECT_EQ(rows[s], (18 + 4 + 2) * 3 + 4) << s;
  EXPECT_EQ(configs.size(), 4u * 76u);  // no duplicate runs
  EXPECT_GT(ok, 4 * 30);
}

void check_Rk45RunsAreOkAndTighterTolIsMoreAccurate() {
  // scenario/projection/dt -> tol -> (error, accepted steps)
  std::map<std::string, std::map<double, std::pair<double, double>>> runs;
  int seen = 0;
  for (const std::vector<std::string>& c : read_rows()) {
    if (c.size() != size_t(kCols) || c[kIntegrator] != "rk45") continue;
    ++seen;
    EXPECT_EQ(c[kStatus], "ok") << "rk45 runs at the bench's settings must all finish";
    const double dt = std::stod(c[kDt]), steps = std::stod(c[kRk45Steps]);
    // every dt interval takes at least one adaptive step (the quick horizon is at least 0.2 s)
    EXPECT_GE(steps, std::floor(0.2 / dt + 0.5)) << "rk45 lands on every dt";
    EXPECT_GE(std::stod(c[kRk45Rejected]), 0.0);
    runs[c[kScenario] + "/" + c[kProjection] + "/" + c[kDt]][std::stod(c[kTol])] = {std::stod(c[kErrMax]), steps};
  }
  EXPECT_EQ(seen, 4 * 4);
  int tighter_is_better = 0;
  for (const auto& [config, by_tol] : runs) {
    ASSERT_EQ(by_tol.size(), 2u) << config;
    const std::pair<double, double> tight = by_tol.begin()->second, loose = by_tol.rbegin()->second;
    // the controller takes at least as many steps for a tighter tolerance ...
    EXPECT_GE(tight.second, loose.second) << config;
    // ... and the error follows it
    if (tight.first < loose.first) ++tighter_is_better;
  }
  EXPECT_GE(tighter_is_better, 1) << "no scenario where a tighter rk45 tol gave a smaller error";
}

void check_RungeKuttaWithProjectionIsAccurate() {
  // the most accurate sweep setting must agree closely with the reference
  std::ifstream f(*dir_ / "bench.csv");
  std::string line;
  std::getline(f, line);
  int seen = 0;
  while (std::getline(f, line)) {
    const std::vector<std::string> c = split(line, ',');
    if (c.size() == size_t(kCols) && c[kEngine] == "loopsim" && c[kMethod] == "ictm" && c[kIntegrator] == "rk4" &&
        c[kProjection] == "on" && std::stod(c[kDt]) <= 2.5e-4 + 1e-12) {
      EXPECT_EQ(c[kStatus], "ok") << line;
      EXPECT_LT(std::stod(c[kErrMax]), 1e-6) << line;
      ++seen;
    }
  }
  EXPECT_GE(seen, 3);
}

void check_PlotsAreImages() {
  for (const char* s : kScenarios) {
    const fs::path p = *dir_ / ("work_precision_" + std::string(s) + ".png");
    ASSERT_TRUE(fs::exists(p)) << p;
    const loopsim::render::Image img = loopsim::render::read_png(p.string());
    EXPECT_GE(img.width, 600);
    EXPECT_GE(img.height, 400);
    // not blank: some dark pixels (text, axes) and some coloured ones (series)
    long dark = 0, colour = 0;
    for (size_t i = 0; i + 2 < img.rgb.size(); i += 3) {
      const int r = img.rgb[i], g = img.rgb[i + 1], b = img.rgb[i + 2];
      if (r < 60 && g < 60 && b < 60) ++dark;
      if (std::abs(r - g) > 60 || std::abs(g - b) > 60) ++colour;
    }
    EXPECT_GT(dark, 1000) << p;
    EXPECT_GT(colour, 200) << p;
  }
}

void check_ReportHasFrontTargetsAndOpCounts() {
  const std::string r = slurp(*dir_ / "report.md");
  for (const char* s : kScenarios) EXPECT_NE(r.find("## " + std::string(s)), std::string::npos) << s;
  for (const char* s : {"Pareto front", "Halving check", "| 0.001 |", "| 1e-06 |", "rk45 beside rk4", "rk45 runs",
                        "Operation counts", "33300 / 19740"})
    EXPECT_NE(r.find(s), std::string::npos) << s;
}

TEST(BenchQuick, OutputsAreCompleteAndWellFormed) {
  dir_ = new fs::path(fs::temp_directory_path() / ("loopsim_bench_" + std::to_string(::getpid())));
  fs::remove_all(*dir_);
  const std::string cmd = std::string(LOOPSIM_BIN) + " bench --quick --out " + dir_->string() + " > " +
                          dir_->string() + ".log 2>&1";
  rc_ = std::system(cmd.c_str());
  { SCOPED_TRACE("Succeeds"); check_Succeeds(); }
  { SCOPED_TRACE("CsvIsCompleteAndWellFormed"); check_CsvIsCompleteAndWellFormed(); }
  { SCOPED_TRACE("RungeKuttaWithProjectionIsAccurate"); check_RungeKuttaWithProjectionIsAccurate(); }
  { SCOPED_TRACE("Rk45RunsAreOkAndTighterTolIsMoreAccurate"); check_Rk45RunsAreOkAndTighterTolIsMoreAccurate(); }
  { SCOPED_TRACE("PlotsAreImages"); check_PlotsAreImages(); }
  { SCOPED_TRACE("ReportHasFrontTargetsAndOpCounts"); check_ReportHasFrontTargetsAndOpCounts(); }
  fs::remove_all(*dir_);
  fs::remove(dir_->string() + ".log");
  delete dir_;
}

}  // namespace

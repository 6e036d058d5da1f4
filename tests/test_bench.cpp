// loopsim bench --quick: the outputs are complete and well formed.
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

#include "render/image.hpp"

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

void check_CsvIsCompleteAndWellFormed() {
  std::ifstream f(*dir_ / "bench.csv");
  ASSERT_TRUE(f) << "no bench.csv";
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line,
            "scenario,engine,method,integrator,projection,dt,ns_per_step,cost_per_sim_s,err_pos_max,err_pos_final,"
            "closure_max,energy_err,status");
  std::map<std::string, int> rows;
  std::set<std::string> configs;
  const std::set<std::string> statuses = {"ok", "diverged", "nan", "singular"};
  int ok = 0;
  while (std::getline(f, line)) {
    const std::vector<std::string> c = split(line, ',');
    ASSERT_EQ(c.size(), 13u) << line;
    ++rows[c[0]];
    configs.insert(c[0] + "/" + c[1] + "/" + c[2] + "/" + c[3] + "/" + c[4] + "/" + c[5]);
    EXPECT_TRUE(statuses.count(c[12])) << line;
    for (int i = 5; i < 12; ++i) {
      char* end = nullptr;
      const double v = std::strtod(c[i].c_str(), &end);
      EXPECT_TRUE(end && *end == '\0' && !c[i].empty()) << "column " << i << ": " << line;
      if (c[12] == "ok") {
        EXPECT_TRUE(std::isfinite(v)) << line;
        EXPECT_GE(v, 0.0) << line;
      }
    }
    if (c[12] == "ok") {
      ++ok;
      EXPECT_GT(std::stod(c[6]), 0.0) << line;  // ns_per_step
      EXPECT_NEAR(std::stod(c[7]), std::stod(c[6]) * 1e-9 / std::stod(c[5]), 1e-3 * std::stod(c[7])) << line;
    }
  }
  // 3 methods x 3 integrators x 2 projections + 2 ODE steppers, 3 dt each
  for (const char* s : kScenarios) EXPECT_EQ(rows[s], (18 + 2) * 3) << s;
  EXPECT_EQ(configs.size(), 4u * 60u);  // no duplicate runs
  EXPECT_GT(ok, 4 * 30);
}

void check_RungeKuttaWithProjectionIsAccurate() {
  // the most accurate sweep setting must agree closely with the reference
  std::ifstream f(*dir_ / "bench.csv");
  std::string line;
  std::getline(f, line);
  int seen = 0;
  while (std::getline(f, line)) {
    const std::vector<std::string> c = split(line, ',');
    if (c.size() == 13 && c[1] == "loopsim" && c[2] == "ictm" && c[3] == "rk4" && c[4] == "on" &&
        std::stod(c[5]) <= 2.5e-4 + 1e-12) {
      EXPECT_EQ(c[12], "ok") << line;
      EXPECT_LT(std::stod(c[8]), 1e-6) << line;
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
  for (const char* s : {"Pareto front", "Halving check", "| 0.001 |", "| 1e-06 |", "Operation counts", "33300 / 19740"})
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
  { SCOPED_TRACE("PlotsAreImages"); check_PlotsAreImages(); }
  { SCOPED_TRACE("ReportHasFrontTargetsAndOpCounts"); check_ReportHasFrontTargetsAndOpCounts(); }
  fs::remove_all(*dir_);
  fs::remove(dir_->string() + ".log");
  delete dir_;
}

}  // namespace

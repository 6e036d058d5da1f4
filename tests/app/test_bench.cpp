// loopsim bench --quick: the outputs are complete and well formed; the rk45
// runs are there, ok, and a tighter tolerance gives a smaller error. On the
// general path (a few evaluations and steps, no timing asserted): --graph
// prints a row per graph scene or mechanism file with its sizes and finite,
// positive times; a graph scene among --scenarios is timed into graph.csv and
// report.md; --scaling covers the ladder of k = 1..16 four-bar loops and the
// platform on N = 3..12 legs; bad flags and bad graph input are refused on
// one line with exit code 2.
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
#include "run_loopsim.hpp"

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

// [SECTION] the general path ---------------------------------------------------

using loopsim::test::RunResult;
using loopsim::test::run_loopsim;

const std::string kAssets = LOOPSIM_ASSETS;
const std::vector<std::string> kTiny = {"--evals", "20", "--steps", "10", "--repeats", "2"};

std::vector<std::string> with_tiny(std::vector<std::string> a) {
  a.insert(a.end(), kTiny.begin(), kTiny.end());
  return a;
}

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(' '), b = s.find_last_not_of(' ');
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> c = split(line, '|');
  std::vector<std::string> out;
  for (size_t i = 1; i + 1 < c.size(); ++i) out.push_back(trim(c[i]));  // the text outside the first and last bar
  return out;
}

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

// The markdown table of `text` whose first column is headed `first`.
Table markdown_table(const std::string& text, const std::string& first) {
  Table t;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line))
    if (line.rfind("| " + first + " |", 0) == 0) {
      t.header = cells(line);
      std::getline(ss, line);  // |---|...
      while (std::getline(ss, line) && line.rfind("|", 0) == 0) t.rows.push_back(cells(line));
      break;
    }
  return t;
}

int column(const Table& t, const std::string& name) {
  for (size_t i = 0; i < t.header.size(); ++i)
    if (t.header[i] == name) return static_cast<int>(i);
  ADD_FAILURE() << "no column " << name;
  return 0;
}

double cell(const Table& t, size_t row, const std::string& name) {
  double v = std::nan("");
  EXPECT_TRUE(number(t.rows[row][column(t, name)], v)) << name << ": '" << t.rows[row][column(t, name)] << "'";
  return v;
}

void expect_positive_times(const Table& t) {
  for (size_t r = 0; r < t.rows.size(); ++r)
    for (const char* c : {"us/eval", "us/step"}) {
      const double v = cell(t, r, c);
      EXPECT_TRUE(std::isfinite(v) && v > 0.0) << t.rows[r][0] << " " << c << " = " << v;
    }
}

TEST(BenchGraph, GraphScenesAndMechanismFilesGetARowWithSizesAndTimes) {
  const fs::path dir = loopsim::test::fresh_test_dir("bench_graph");
  const RunResult r = run_loopsim(
      with_tiny({"bench", "--graph", "--scenarios", "four-bar-swing,delta-sway," + kAssets + "/mechanisms/five_bar.json"}),
      dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Table t = markdown_table(r.out, "scene");
  const std::vector<std::string> header = {"scene", "mechanism", "joints", "loops", "rows", "rank", "DOF",
                                           "dt (s)", "us/eval", "us/step", "spread eval / step"};
  EXPECT_EQ(t.header, header) << r.out;
  ASSERT_EQ(t.rows.size(), 3u) << r.out;
  for (const auto& row : t.rows) ASSERT_EQ(row.size(), header.size());
  // name, file, joints, loops, rows, rank, DOF (the mechanisms' own, docs/mechanisms.md)
  const std::vector<std::vector<std::string>> want = {
      {"four-bar-swing", "four_bar.json", "3", "1", "5", "2", "1"},
      {"delta-sway", "delta.json", "18", "5", "15", "15", "3"},
      {"five-bar", "five_bar.json", "4", "1", "5", "2", "2"}};
  for (size_t i = 0; i < want.size(); ++i)
    for (size_t c = 0; c < want[i].size(); ++c) EXPECT_EQ(t.rows[i][c], want[i][c]) << "row " << i << " " << header[c];
  expect_positive_times(t);
  EXPECT_DOUBLE_EQ(cell(t, 0, "dt (s)"), 0.001);
  EXPECT_NE(r.out.find("CPU: "), std::string::npos);
  EXPECT_NE(r.out.find("No operation counts"), std::string::npos) << "the word on why the general path has none";
}

TEST(BenchGraph, WithoutAListGraphTimesEveryShippedGraphScene) {
  const fs::path dir = loopsim::test::fresh_test_dir("bench_graph");
  const RunResult r = run_loopsim({"bench", "--graph", "--evals", "1", "--steps", "1", "--repeats", "1"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Table t = markdown_table(r.out, "scene");
  std::set<std::string> names;
  for (const auto& row : t.rows) names.insert(row[0]);
  const std::set<std::string> shipped = {"delta-sway",         "five-bar-swing",      "four-bar-swing",
                                         "hexapod-rss-sway",   "knee-leg-swing",      "rrr-redundant-push",
                                         "rrr-redundant-track", "ruu-sway",           "t3-arm-turn"};
  EXPECT_EQ(names, shipped) << r.out;
  expect_positive_times(t);
}

TEST(BenchGraph, AGraphSceneAmongTheScenariosIsTimedIntoGraphCsvAndTheReport) {
  const fs::path dir = loopsim::test::fresh_test_dir("bench_graph");
  const RunResult r = run_loopsim(with_tiny({"bench", "--scenarios", "four-bar-swing,knee-leg-swing", "--out",
                                             (dir / "b").string()}),
                                  dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "b" / "bench.csv")) << "no chain scene: no sweep";
  std::ifstream f(dir / "b" / "graph.csv");
  std::string line;
  ASSERT_TRUE(std::getline(f, line));
  EXPECT_EQ(line, "name,mechanism,joints,loops,rows,rank,dof,dt,steps,us_eval,us_step,eval_spread,step_spread");
  std::vector<std::vector<std::string>> rows;
  while (std::getline(f, line)) rows.push_back(split(line, ','));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0][0], "four-bar-swing");
  EXPECT_EQ(rows[1][0], "knee-leg-swing");
  for (const auto& c : rows) {
    ASSERT_EQ(c.size(), 13u);
    EXPECT_EQ(c[8], "10") << "--steps";
    for (int i = 2; i < 13; ++i) {
      double v = 0;
      EXPECT_TRUE(number(c[i], v) && std::isfinite(v) && v >= 0.0) << "column " << i << ": " << c[i];
      if (i == 9 || i == 10) {
        EXPECT_GT(v, 0.0) << "column " << i;
      }
    }
  }
  const std::string report = slurp(dir / "b" / "report.md");
  EXPECT_NE(report.find("## General path"), std::string::npos);
  EXPECT_EQ(markdown_table(report, "scenario").rows.size(), 2u);
  EXPECT_EQ(markdown_table(r.out, "scenario").rows.size(), 2u) << r.out;
}

TEST(BenchGraph, ScalingCoversTheLadderAndTheLeggedPlatform) {
  const fs::path dir = loopsim::test::fresh_test_dir("bench_graph");
  const RunResult r = run_loopsim({"bench", "--scaling", "--evals", "2", "--steps", "2", "--repeats", "1"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Table ladder = markdown_table(r.out, "k"), legs = markdown_table(r.out, "N");
  ASSERT_EQ(ladder.rows.size(), 16u) << r.out;
  ASSERT_EQ(legs.rows.size(), 10u) << r.out;
  for (int k = 1; k <= 16; ++k) {
    const size_t i = k - 1;
    EXPECT_EQ(cell(ladder, i, "k"), k);
    EXPECT_EQ(cell(ladder, i, "joints"), 3 * k);
    EXPECT_EQ(cell(ladder, i, "loops"), k);
    EXPECT_EQ(cell(ladder, i, "rows"), 5 * k);
    EXPECT_EQ(cell(ladder, i, "rank"), 2 * k);
    EXPECT_EQ(cell(ladder, i, "DOF"), k);
    EXPECT_EQ(ladder.rows[i].back().empty(), k % 2 == 1) << "an exponent against k/2 for even k";
  }
  for (int n = 3; n <= 12; ++n) {
    const size_t i = n - 3;
    EXPECT_EQ(cell(legs, i, "N"), n);
    EXPECT_EQ(cell(legs, i, "joints"), 6 * n);
    EXPECT_EQ(cell(legs, i, "loops"), n - 1);
    EXPECT_EQ(cell(legs, i, "rows"), 6 * (n - 1));
    EXPECT_EQ(cell(legs, i, "rank"), 6 * (n - 1));
    EXPECT_EQ(cell(legs, i, "DOF"), 6);
  }
  expect_positive_times(ladder);
  expect_positive_times(legs);
  EXPECT_NE(r.out.find("Least-squares fit over k = 1..16"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Least-squares fit over N = 3..12"), std::string::npos) << r.out;
}

TEST(BenchGraph, BadFlagsAndBadGraphInputAreRefusedOnOneLine) {
  const fs::path dir = loopsim::test::fresh_test_dir("bench_graph");
  {
    std::ofstream(dir / "bad-law.json") << R"({"name": "bad-law", "mechanism": ")" << kAssets
                                         << R"(/mechanisms/four_bar.json", "actuator": {"law": "bogus"}})";
    std::ofstream(dir / "broken.json")
        << R"({"name": "broken", "bodies": [{"name": "crank", "mass": 1, "com": [0, 0, 0], "inertia": [1, 1, 1],)"
        << R"( "joint": {"name": "pin", "type": "revolute", "parent": "nowhere", "axis": [0, 0, 1]}}]})";
  }
  const std::string bad_law = (dir / "bad-law.json").string(), broken = (dir / "broken.json").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--graph", "--evals", "0"}, "--evals"},
      {{"--graph", "--steps", "x"}, "--steps"},
      {{"--scaling", "--repeats", "101"}, "--repeats"},
      {{"--graph", "--scenarios", "shoulder-track"}, "--graph"},
      {{"--graph", "--scenarios", bad_law}, "law"},
      {{"--graph", "--scenarios", broken}, "nowhere"},
      {{"--scenarios", bad_law, "--out", (dir / "o1").string()}, "law"},
      {{"--scenarios", "four-bar-swing,no-such-scene", "--out", (dir / "o2").string()}, "no-such-scene"},
      {{"--scaling", "--out", (dir / "o3").string()}, "--out"},
      {{"--scaling", "--scenarios", "four-bar-swing"}, "--scenarios"},
      {{"--op-counts", "--graph"}, "--op-counts"},
  };
  for (const auto& [flags, names] : cases) {
    std::vector<std::string> a = {"bench"};
    a.insert(a.end(), flags.begin(), flags.end());
    std::string shown;
    for (const std::string& s : a) shown += s + " ";
    const RunResult r = run_loopsim(a, dir);
    EXPECT_EQ(r.code, 2) << shown << r.err;
    EXPECT_EQ(r.out, "") << shown;
    EXPECT_EQ(r.err.rfind("loopsim: error: ", 0), 0u) << shown << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << shown << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << shown << r.err;
  }
  for (const char* o : {"o1", "o2", "o3"}) EXPECT_FALSE(fs::exists(dir / o)) << o << ": nothing written on bad input";
}

}  // namespace

// The command line: help, version, the simulate CSV, and bad input (a one-line
// error naming the file and field, exit code 2, no crash).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "fixtures.hpp"
#include "sim/model/solver.hpp"

namespace loopsim {
namespace {

namespace fs = std::filesystem;

struct Result {
  int code = -1;
  std::string out, err;
};

// Where run() keeps each command's stderr (removed by the fixture's TearDown).
fs::path stderr_dir() { return fs::temp_directory_path() / ("loopsim_cli_" + std::to_string(getpid())); }

Result run(const std::string& args) {
  static int counter = 0;
  const fs::path dir = stderr_dir();
  fs::create_directories(dir);
  const std::string err_file = (dir / ("stderr" + std::to_string(counter++) + ".txt")).string();
  const std::string cmd = std::string(LOOPSIM_BIN) + " " + args + " 2>" + err_file;
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_file);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  return r;
}

class Cli : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() / ("loopsim_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    fs::copy(std::string(LOOPSIM_ASSETS) + "/mechanisms", dir / "mechanisms");
    fs::create_directories(dir / "scenes");
  }
  void TearDown() override {
    fs::remove_all(dir);
    fs::remove_all(stderr_dir());
  }
  nlohmann::json read(const std::string& rel) {
    std::ifstream in(std::string(LOOPSIM_ASSETS) + "/" + rel);
    return nlohmann::json::parse(in);
  }
  std::string write(const std::string& rel, const std::string& text) {
    const fs::path p = dir / rel;
    std::ofstream(p) << text;
    return p.string();
  }
  std::string write_json(const std::string& rel, const nlohmann::json& j) { return write(rel, j.dump(2)); }
  // Exactly one line on stderr, exit code 2, naming the file and the field.
  void expect_input_error(const Result& r, const std::string& file, const std::string& field) {
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(field), std::string::npos) << r.err;
  }
};

TEST_F(Cli, HelpAndVersion) {
  EXPECT_EQ(run("--help").code, 0);
  EXPECT_NE(run("--help").out.find("simulate"), std::string::npos);
  EXPECT_EQ(run("simulate --help").code, 0);
  EXPECT_NE(run("simulate --help").out.find("--projection"), std::string::npos);
  EXPECT_EQ(run("inspect --help").code, 0);
  EXPECT_NE(run("--version").out.find("loopsim "), std::string::npos);
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
}

// The command table is what --help lists and what main dispatches: every
// command is listed with its summary and answers its own --help.
TEST_F(Cli, EveryCommandOfTheTableIsListedAndAnswersHelp) {
  const Result top = run("--help");
  for (const Command& c : kCommands) {
    SCOPED_TRACE(c.name);
    EXPECT_NE(top.out.find(std::string("  ") + c.name + " "), std::string::npos) << top.out;
    EXPECT_NE(top.out.find(c.summary), std::string::npos) << top.out;
    const Result h = run(std::string(c.name) + " --help");
    EXPECT_EQ(h.code, 0) << h.err;
    EXPECT_NE(h.out.find("usage:"), std::string::npos) << h.out;
  }
}

// The solver flags' help names every method, integrator and policy of the
// name tables (sim/model/solver.hpp).
TEST_F(Cli, HelpNamesEveryChoiceOfTheNameTables) {
  for (const char* cmd : {"simulate", "render", "view"}) {
    SCOPED_TRACE(cmd);
    const std::string out = run(std::string(cmd) + " --help").out;
    EXPECT_NE(out.find(name_list(kMethods, "|")), std::string::npos) << out;
    EXPECT_NE(out.find(name_list(kIntegrators, "|")), std::string::npos) << out;
    EXPECT_NE(out.find(name_list(kPolicies, "|")), std::string::npos) << out;
  }
}

TEST_F(Cli, SimulateWritesTheTrajectoryCsv) {
  const std::string out = (dir / "t.csv").string();
  // a scene without the command is a bad command line: nothing is simulated or written
  const Result r = run(test::scene_path("stewart-track") + " --duration 0.01 --out " + out);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(test::scene_path("stewart-track")), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  const Result s = run("simulate " + test::scene_path("stewart-track") + " --duration 0.01 --dt 0.0005 --out " + out);
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_NE(s.out.find("ns/step"), std::string::npos);
  std::ifstream in(out);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("t,q_a0,q_a1,q_a2,q_a3,q_a4,q_a5,qd_a0,", 0), 0u) << header;
  for (const char* col : {",tau_a5,", ",platform.x,platform.y,platform.z,platform.vx,platform.vy,platform.vz,"
                          "platform.wx,platform.wy,platform.wz,platform.qw,platform.qx,platform.qy,platform.qz,",
                          ",leg5.upper.wz,", ",closure_pos,closure_vel,energy"})
    EXPECT_NE(header.find(col), std::string::npos) << col;
  int rows = 0;
  std::string first;
  while (std::getline(in, line)) {
    if (rows == 0) first = line;
    ++rows;
  }
  EXPECT_EQ(rows, 21) << "t = 0 and one row per step";
  EXPECT_EQ(first.rfind("0,", 0), 0u);
  const Result every = run("simulate " + test::scene_path("shoulder-coast") + " --duration 0.1 --every 10 --out " + out);
  ASSERT_EQ(every.code, 0) << every.err;
  std::ifstream in2(out);
  rows = -1;
  while (std::getline(in2, line)) ++rows;
  EXPECT_EQ(rows, 11);
}

TEST_F(Cli, InspectPrintsTheModel) {
  const Result r = run("inspect " + test::scene_path("stewart-track"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("N_L = 6"), std::string::npos);
  EXPECT_NE(r.out.find("N_p = 30"), std::string::npos);
  EXPECT_NE(r.out.find("1.176424"), std::string::npos);
  EXPECT_NE(r.out.find("singular   no"), std::string::npos);
}

TEST_F(Cli, MalformedJson) {
  const std::string f = write("scenes/bad.json", "{ \"name\": \"x\", ");
  expect_input_error(run("simulate " + f), f, "malformed JSON");
}

TEST_F(Cli, UnknownField) {
  auto j = read("scenes/stewart-track.json");
  j["mechanism"] = "../mechanisms/stewart_platform.json";
  j["solver"]["stepsize"] = 0.001;
  const std::string f = write_json("scenes/unknown.json", j);
  expect_input_error(run("simulate " + f), f, "solver.stepsize");
}

TEST_F(Cli, MissingField) {
  auto j = read("scenes/stewart-track.json");
  j.erase("gravity");
  const std::string f = write_json("scenes/missing.json", j);
  expect_input_error(run("simulate " + f), f, "gravity");
}

TEST_F(Cli, NegativeMass) {
  auto m = read("mechanisms/stewart_platform.json");
  m["chains"][2]["bodies"][0]["mass"] = -1.5;
  const std::string mf = write_json("mechanisms/stewart_platform.json", m);
  const std::string f = write_json("scenes/s.json", read("scenes/stewart-track.json"));
  expect_input_error(run("simulate " + f), mf, "chains[2].bodies[0].mass");
}

TEST_F(Cli, UnreachableHomePose) {
  auto m = read("mechanisms/stewart_platform.json");
  m["home"]["position"] = {0.0, 0.0, 3.0};  // legs would be 3 m long
  const std::string mf = write_json("mechanisms/stewart_platform.json", m);
  const std::string f = write_json("scenes/s.json", read("scenes/stewart-track.json"));
  const Result r = run("simulate " + f);
  expect_input_error(r, mf, "home");
  EXPECT_NE(r.err.find("unreachable"), std::string::npos) << r.err;
}

TEST_F(Cli, NonPositiveTimeStep) {
  auto j = read("scenes/shoulder-coast.json");
  j["solver"]["dt"] = 0.0;
  const std::string f = write_json("scenes/dt.json", j);
  expect_input_error(run("simulate " + f), f, "solver.dt");
  const Result flag = run("simulate " + test::scene_path("shoulder-coast") + " --dt -0.001");
  EXPECT_EQ(flag.code, 2);
  EXPECT_NE(flag.err.find("--dt"), std::string::npos) << flag.err;
  const Result nodiv = run("simulate " + test::scene_path("stewart-track") + " --dt 0.0003");
  EXPECT_EQ(nodiv.code, 2);
  EXPECT_NE(nodiv.err.find("divide the control period"), std::string::npos) << nodiv.err;
}

TEST_F(Cli, UnknownMethod) {
  const Result flag = run("simulate " + test::scene_path("shoulder-coast") + " --method magic");
  EXPECT_EQ(flag.code, 2);
  EXPECT_NE(flag.err.find("--method"), std::string::npos) << flag.err;
  EXPECT_EQ(std::count(flag.err.begin(), flag.err.end(), '\n'), 1);
  auto j = read("scenes/shoulder-coast.json");
  j["solver"]["method"] = "magic";
  const std::string f = write_json("scenes/m.json", j);
  expect_input_error(run("simulate " + f), f, "solver.method");
}

TEST_F(Cli, BadFlags) {
  for (const std::string args : {"--projection maybe", "--every 0", "--integrator leapfrog", "--frobnicate",
                                 "--duration -1", "--dt abc"}) {
    const Result r = run("simulate " + test::scene_path("shoulder-coast") + " " + args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
  }
  EXPECT_EQ(run("simulate /nonexistent/scene.json").code, 2);
}

}  // namespace
}  // namespace loopsim

namespace loopsim {
namespace {

// With the paper's fixed choice (independent = actuated joints) shoulder-coast
// runs into the direct-kinematic singularity near t = 3.98 s: the run must
// stop there with the time and the condition number, keeping the rows so far.
TEST_F(Cli, SingularMechanismStopsWithTimeAndConditionAndKeepsOutput) {
  auto j = read("scenes/shoulder-coast.json");
  j["solver"]["singular_rcond_min"] = 1e-4;
  const std::string f = write_json("scenes/singular.json", j);
  const std::string out = (dir / "singular.csv").string();
  const Result r = run("simulate " + f + " --method hocm --independent actuated --out " + out);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("t = 3.9"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("condition number"), std::string::npos) << r.err;
  std::ifstream in(out);
  std::string header, line, last;
  std::getline(in, header);
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    last = line;
  }
  EXPECT_GT(rows, 3900);
  EXPECT_LT(rows, 4000);
  EXPECT_EQ(std::count(last.begin(), last.end(), ','), std::count(header.begin(), header.end(), ',')) << "complete rows";
  // the adaptive default passes the same configuration
  const Result ok = run("simulate " + f + " --method hocm --out " + out);
  EXPECT_EQ(ok.code, 0) << ok.err;
}

}  // namespace
}  // namespace loopsim

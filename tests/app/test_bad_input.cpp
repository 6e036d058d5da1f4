// Inputs that must end in the one-line exit-2 message, quickly and within a
// memory bound: numbers beyond a double, files that are not regular files,
// control characters, duplicate keys and names, bad torque histories, ranges
// that make no sense, bad flags. And inspect on a singular start (exit 3).
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "fixtures.hpp"
#include "run_loopsim.hpp"

namespace loopsim {
namespace {

namespace fs = std::filesystem;

class BadInput : public ::testing::Test {
 protected:
  test::ScratchDir scratch{"loopsim_bad_input"};
  fs::path dir = scratch.path();

  void SetUp() override {
    fs::copy(std::string(LOOPSIM_ASSETS) + "/mechanisms", dir / "mechanisms");
    fs::create_directories(dir / "scenes");
  }
  void TearDown() override {
    if (!HasFailure()) scratch.remove();
  }
  static nlohmann::json asset(const std::string& rel) {
    return nlohmann::json::parse(test::slurp(std::string(LOOPSIM_ASSETS) + "/" + rel));
  }
  std::string write(const std::string& rel, const std::string& text) {
    std::ofstream(dir / rel) << text;
    return (dir / rel).string();
  }
  std::string scene(const std::string& rel, const nlohmann::json& j) { return write(rel, j.dump(2)); }

  // loopsim under a 5 s alarm and a 1 GiB address-space limit.
  test::RunResult run(const std::vector<std::string>& args, double* seconds = nullptr) {
    const auto t0 = std::chrono::steady_clock::now();
    test::RunResult r = test::run_loopsim(args, dir, nullptr, [] {
      alarm(5);
      const rlimit as{1ul << 30, 1ul << 30};
      setrlimit(RLIMIT_AS, &as);
    });
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (seconds) *seconds = s;
    return r;
  }
  // Exit code 2 within a second, one line on stderr naming the file and the field.
  void expect_refused(const std::vector<std::string>& args, const std::string& file, const std::string& field) {
    std::string cmd;
    for (const auto& a : args) cmd += a + " ";
    double seconds = 0;
    const test::RunResult r = run(args, &seconds);
    EXPECT_EQ(r.code, 2) << cmd << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << cmd << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("loopsim: error: ", 0), 0u) << cmd << "\n" << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << cmd << "\n" << r.err;
    EXPECT_NE(r.err.find(field), std::string::npos) << cmd << "\n" << r.err;
    EXPECT_LT(seconds, 1.0) << cmd;
  }
  // A scene on a copy of its mechanism with `edit` applied to the scene JSON.
  std::string scene_with(const std::string& name, const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = asset("scenes/" + name + ".json");
    edit(j);
    return scene("scenes/" + name + "-bad.json", j);
  }
};

TEST_F(BadInput, NumbersBeyondADouble) {
  std::string text = asset("scenes/shoulder-coast.json").dump();
  const std::string f = write("scenes/overflow.json", text.replace(text.find("\"duration\":") + 11, 0, "1e400,\"x\":"));
  expect_refused({"simulate", f}, f, "field 'duration'");
  auto m = asset("mechanisms/planar_shoulder.json");
  std::string mt = m.dump();
  const std::string big(400, '7');
  mt.replace(mt.find("\"mass\":") + 7, 0, big + ",\"y\":");
  const std::string mf = write("mechanisms/planar_shoulder.json", mt);
  const std::string sf = scene("scenes/s.json", asset("scenes/shoulder-coast.json"));
  expect_refused({"simulate", sf}, mf, "mass");
  expect_refused({"inspect", sf}, mf, "beyond the range of a double");
}

// NaN and Infinity are not JSON: the message names the field as every other
// error does, with the line and column.
TEST_F(BadInput, NanAndInfinityLiteralsNameTheField) {
  auto with_literal = [](std::string text, const std::string& key, const std::string& literal) {
    const size_t at = text.find("\"" + key + "\":") + key.size() + 3;
    const size_t end = text.find_first_of(",}]", at);
    return text.replace(at, end - at, literal);
  };
  const std::string coast = asset("scenes/shoulder-coast.json").dump();
  for (const std::string literal : {"NaN", "Infinity", "-Infinity", "nan", "inf"}) {
    const std::string f = write("scenes/literal.json", with_literal(coast, "dt", literal));
    expect_refused({"simulate", f}, f + ": field 'solver.dt': not a finite number: '" + literal + "'", "line 1, column");
  }
  std::string g = coast;
  g.replace(g.find("\"gravity\":") + 10, 0, "[0, 0, NaN], \"x\": ");
  const std::string gf = write("scenes/gravity.json", g);
  expect_refused({"simulate", gf}, gf + ": field 'gravity[2]'", "not a finite number");
  const std::string mt = with_literal(asset("mechanisms/planar_shoulder.json").dump(), "mass", "Infinity");
  const std::string mf = write("mechanisms/planar_shoulder.json", mt);
  const std::string sf = scene("scenes/s.json", asset("scenes/shoulder-coast.json"));
  expect_refused({"simulate", sf}, mf + ": field 'chains[0].bodies[0].mass': not a finite number: 'Infinity'", "line 1, column");
}

TEST_F(BadInput, FilesThatAreNotRegularFiles) {
  const fs::path fifo = dir / "mechanisms" / "fifo.json";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  const std::string dir_path = (dir / "mechanisms").string();
  const std::string loop = (dir / "loop.json").string();
  fs::create_symlink(dir / "loop2.json", loop);
  fs::create_symlink(dir / "loop.json", dir / "loop2.json");
  const std::string long_name = (dir / (std::string(300, 'n') + ".json")).string();
  for (const std::string& target : {fifo.string(), std::string("/dev/zero"), std::string("/dev/urandom"), dir_path,
                                    loop, long_name}) {
    // as the scene itself, and as the scene's mechanism
    expect_refused({"simulate", target}, target, "");
    const std::string f = scene_with("shoulder-coast", [&](nlohmann::json& j) { j["mechanism"] = target; });
    expect_refused({"simulate", f}, f, "field 'mechanism'");
    // as a torque history
    const std::string c = scene_with("shoulder-coast", [&](nlohmann::json& j) {
      j["actuator"] = {{"law", "csv"}, {"file", target}};
    });
    expect_refused({"inspect", c}, target, "");
  }
  const std::string f = scene_with("shoulder-coast", [&](nlohmann::json& j) { j["mechanism"] = "../mechanisms/fifo.json"; });
  expect_refused({"simulate", f}, "fifo.json", "FIFO");
  expect_refused({"simulate", "/dev/zero"}, "/dev/zero", "not a regular file");
}

TEST_F(BadInput, OversizedFile) {
  const std::string f = write("scenes/big.json", "{\"name\": \"" + std::string(17 << 20, 'x') + "\"}");
  expect_refused({"simulate", f}, f, "larger than 16 MiB");
}

TEST_F(BadInput, ControlCharactersAreEscaped) {
  const std::string f = scene_with("shoulder-coast", [](nlohmann::json& j) {
    j["solver"]["method"] = "ic\ntm\r\x01";
    j["tab\tkey"] = 1;
  });
  expect_refused({"simulate", f}, f, "solver.method");
  const test::RunResult r = run({"simulate", f});
  EXPECT_NE(r.err.find("'ic\\ntm\\r\\x01'"), std::string::npos) << r.err;
  expect_refused({"simulate", test::scene_path("shoulder-coast"), "--method", "a\nb"}, "--method", "a\\nb");
  expect_refused({"simulate", "no\nsuch\tfile.json"}, "no\\nsuch\\tfile.json", "not found");
  const std::string n = scene_with("shoulder-coast", [](nlohmann::json& j) { j["name"] = "two\nlines"; });
  expect_refused({"simulate", n}, n, "field 'name'");
}

TEST_F(BadInput, DuplicateKeysAndNames) {
  std::string text = asset("scenes/shoulder-coast.json").dump();
  text.replace(text.find("\"dt\":"), 0, "\"dt\": 0.5, ");
  const std::string f = write("scenes/dup.json", text);
  expect_refused({"simulate", f}, f, "field 'solver.dt': duplicate key");
  auto m = asset("mechanisms/planar_shoulder.json");
  m["chains"][1]["bodies"][0]["name"] = m["chains"][0]["bodies"][0]["name"];
  const std::string mf = write("mechanisms/planar_shoulder.json", m.dump());
  const std::string sf = scene("scenes/s.json", asset("scenes/shoulder-coast.json"));
  expect_refused({"simulate", sf}, mf, "field 'chains[1].bodies[0].name'");
  m = asset("mechanisms/planar_shoulder.json");
  m["chains"][2]["name"] = m["chains"][0]["name"];
  write("mechanisms/planar_shoulder.json", m.dump());
  expect_refused({"simulate", sf}, mf, "field 'chains[2].name'");
  std::string mt = asset("mechanisms/planar_shoulder.json").dump();
  mt.replace(mt.find("\"joints\":") + 10, 0, "{\"a\": 1, \"a\": 2}, ");
  write("mechanisms/planar_shoulder.json", mt);
  expect_refused({"simulate", sf}, mf, "field 'chains[0].joints[0].a': duplicate key");
}

TEST_F(BadInput, TorqueHistory) {
  const std::string header = "t,tau_a0,tau_a1,tau_a2\n";
  const std::string f = scene_with("shoulder-coast", [](nlohmann::json& j) {
    j["actuator"] = {{"law", "csv"}, {"file", "torques.csv"}};
  });
  const std::string c = (dir / "scenes" / "torques.csv").string();
  write("scenes/torques.csv", header + "0,1,2,3\n0.001,1x,2,3\n");
  expect_refused({"inspect", f}, c + ":3", "column 'tau_a0': not a finite number: '1x'");
  write("scenes/torques.csv", header + "0.5,1,2,3\n");
  expect_refused({"inspect", f}, c + ":2", "the first row must be at t = 0");
  write("scenes/torques.csv", header + "0,1,2,3\n0.002,1,2,3\n0.002,1,2,3\n");
  expect_refused({"inspect", f}, c + ":4", "time must increase strictly");
  write("scenes/torques.csv", header + "0,1,2,3\nnan,1,2,3\n");
  expect_refused({"inspect", f}, c + ":3", "column 't'");
  write("scenes/torques.csv", header + "0,1,2\n");
  expect_refused({"inspect", f}, c + ":2", "columns");
  write("scenes/torques.csv", header + "0,1,2,3\n0.001,1,2,3\n");
  EXPECT_EQ(run({"inspect", f}).code, 0);
}

TEST_F(BadInput, SceneRanges) {
  const std::string sc = "shoulder-track";
  expect_refused({"simulate", scene_with(sc, [](auto& j) { j["actuator"]["period"] = 1e300; })}, "-bad.json",
                 "field 'actuator.period'");
  expect_refused({"simulate", scene_with(sc, [](auto& j) { j["solver"]["dt"] = 1e-12; })}, "-bad.json",
                 "field 'solver.dt'");
  expect_refused({"simulate", scene_with(sc, [](auto& j) { j["duration"] = 1e300; })}, "-bad.json",
                 "field 'duration'");
  expect_refused({"simulate", scene_with(sc, [](auto& j) { j["duration"] = 1e-4; })}, "-bad.json",
                 "longer than the duration");
  expect_refused({"simulate", scene_with(sc, [](auto& j) { j["render"]["plots"][0]["window"] = 1e-20; })},
                 "-bad.json", "field 'render.plots[0].window'");
  expect_refused({"simulate", scene_with(sc, [](auto& j) { j["render"]["camera"]["distance"] = 1e-300; })},
                 "-bad.json", "field 'render.camera.distance'");
  expect_refused({"simulate", scene_with(sc, [](auto& j) { j["ode"] = {{"iterations", 5e6}}; })}, "-bad.json",
                 "field 'ode.iterations'");
  expect_refused({"simulate", scene_with(sc, [](auto& j) { j["gravity"][0] = 5e-320; })}, "-bad.json",
                 "field 'gravity'");
}

TEST_F(BadInput, Flags) {
  const std::string s = test::scene_path("shoulder-track");
  const std::string out = (dir / "frames").string();
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"simulate", s, "--dt", ""},
           {"simulate", s, "--dt="},
           {"simulate", s, "--out", ""},
           {"simulate", s, "--dt", "0.001", "--dt", "0.002"},
           {"simulate", s, "--dt=0.001", "--dt", "0.001"},
           {"simulate", s, "--compare-ode", "--compare-ode"},
           {"simulate", s, "--dt", "1e-300"},
           {"simulate", s, "--dt", "1e-320"},
           {"simulate", s, "--duration", "1e300"},
           {"simulate", s, "--duration", "0.0001"},
           {"simulate", s, "--every", "99999999999999999999"},
           {"simulate", s, "--compare-ode", "--ode-iterations", "5000000"},
           {"simulate", s, "--compare-ode", "--ode-dt", "1e-300"},
           {"render", s, "--out", out, "--dt", "1e-300"},
           {"render", s, "--out", out, "--size", "99999999999x720"},
           {"render", s, "--out", out, "--size", "1280x4294967312"},
           {"render", s, "--out", out, "--size", "1280x720x3"},
           {"render", s, "--out", out, "--camera", "nan,10,3"},
           {"render", s, "--out", out, "--camera", "10,inf,3"},
           {"render", s, "--out", out, "--camera", "10,10,1e-310"},
           {"render", s, "--out", out, "--camera", "1e300,10,3"},
           {"render", s, "--out", out, "--threads", "4294967297"},
       }) {
    std::string flag;
    for (const std::string& a : args)
      if (a.rfind("--", 0) == 0) flag = a.substr(0, a.find('='));
    expect_refused(args, flag, flag);
  }
  const test::RunResult twice = run({"simulate", s, "--dt", "0.001", "--dt", "0.002"});
  EXPECT_NE(twice.err.find("--dt: given twice"), std::string::npos) << twice.err;
  const test::RunResult empty = run({"simulate", s, "--dt", ""});
  EXPECT_NE(empty.err.find("--dt: empty value"), std::string::npos) << empty.err;
}

// A start below singular_rcond_min: inspect still reports the conditioning.
TEST_F(BadInput, InspectReportsASingularStart) {
  const std::string f = scene_with("shoulder-coast", [](auto& j) { j["solver"]["singular_rcond_min"] = 0.9; });
  const test::RunResult r = run({"inspect", f});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.out.find("HOCM [A]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("singular   yes"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(f), std::string::npos) << r.err;
  const test::RunResult ok = run({"inspect", test::scene_path("shoulder-coast")});
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(ok.out.find("singular   no"), std::string::npos) << ok.out;
}

}  // namespace
}  // namespace loopsim

// Output paths (README "Exit codes"): a device node, a FIFO, a folder where a
// file is wanted and the reverse, a symbolic link loop, a name too long and a
// read-only file system are refused with exit 2 naming the flag and the path,
// before any work, and what is there is left as it was; a file-size limit and
// a closed or full stdout are exit 1 with a line; a second writer of one
// output is refused naming the first (or both publish whole files); bench
// checks --jobs and LOOPSIM_SIMD before it writes anything and stops cleanly
// on SIGTERM; warnings are printed before a stop. The read-only file system
// and the full disk are tmpfs mounts (skipped where mount is not allowed).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "fixtures.hpp"
#include "run_loopsim.hpp"

namespace loopsim {
namespace {

namespace fs = std::filesystem;
using test::RunResult;
using Seconds = std::chrono::duration<double>;

const std::vector<std::string> kSmallRender = {"--size", "64x48", "--fps", "5", "--duration", "0.2"};

long count_lines(const std::string& s) { return static_cast<long>(std::count(s.begin(), s.end(), '\n')); }

mode_t mode_of(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 ? st.st_mode : 0;
}

// Every line has as many fields as the header (no mixed or cut rows).
void expect_whole_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string header, line;
  ASSERT_TRUE(std::getline(in, header)) << p;
  const auto fields = std::count(header.begin(), header.end(), ',');
  for (long n = 1; std::getline(in, line); ++n)
    ASSERT_EQ(std::count(line.begin(), line.end(), ','), fields) << p << " line " << n;
}

// A child that is killed and reaped whatever the test's outcome.
struct Child {
  pid_t pid = -1;
  fs::path dir;
  ~Child() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
  RunResult wait() {
    const RunResult r = test::wait_loopsim(pid, dir);
    pid = -1;
    return r;
  }
};

class OutputPaths : public ::testing::Test {
 protected:
  fs::path dir;
  std::vector<fs::path> mounts;

  void SetUp() override {
    dir = loopsim::test::fresh_test_dir("loopsim_op");
  }
  void TearDown() override {
    for (const fs::path& m : mounts) ::umount2(m.c_str(), MNT_DETACH);
    if (!HasFailure()) fs::remove_all(dir);
  }

  Child start(const std::vector<std::string>& args, const std::string& sub,
              const std::function<void()>& in_child = {}) {
    Child c;
    c.dir = dir / sub;
    fs::create_directories(c.dir);
    c.pid = test::spawn_loopsim(args, c.dir, nullptr, in_child);
    return c;
  }
  // Killed after `limit` (code -1): today's code may wait forever on a FIFO.
  RunResult run(const std::vector<std::string>& args, const std::function<void()>& in_child = {},
                double limit = 60) {
    Child c = start(args, "run", in_child);
    const auto t0 = std::chrono::steady_clock::now();
    for (;;) {
      siginfo_t info{};
      if (::waitid(P_PID, c.pid, &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid != 0) return c.wait();
      if (Seconds(std::chrono::steady_clock::now() - t0).count() > limit) return RunResult{};
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  RunResult simulate(const std::string& out, const std::function<void()>& in_child = {}) {
    return run({"simulate", test::scene_path(test::shoulder), "--duration", "0.05", "--out", out}, in_child);
  }
  RunResult render(const std::string& out, const std::vector<std::string>& more = {}) {
    std::vector<std::string> a = {"render", test::scene_path(test::shoulder), "--out", out};
    a.insert(a.end(), kSmallRender.begin(), kSmallRender.end());
    a.insert(a.end(), more.begin(), more.end());
    return run(a);
  }
  RunResult bench(const std::string& out, const std::vector<std::string>& more = {}) {
    std::vector<std::string> a = {"bench", "--quick", "--scenarios", test::shoulder, "--out", out};
    a.insert(a.end(), more.begin(), more.end());
    return run(a);
  }
  // Exit 2, one line naming the flag and the path.
  void expect_refused(const RunResult& r, const std::string& flag, const std::string& path) {
    EXPECT_EQ(r.code, 2) << r.out << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(flag + ": "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  }
  bool mount_tmpfs(const fs::path& at, const std::string& options, unsigned long flags = 0) {
    fs::create_directories(at);
    if (::mount("tmpfs", at.c_str(), "tmpfs", flags, options.c_str()) != 0) return false;
    mounts.push_back(at);
    return true;
  }
};

TEST_F(OutputPaths, DeviceNodesAreRefusedAndLeftAsTheyAre) {
  for (const char* node : {"/dev/null", "/dev/full"}) {
    SCOPED_TRACE(node);
    expect_refused(simulate(node), "--out", node);
    EXPECT_TRUE(S_ISCHR(mode_of(node)));
  }
  // replacing or writing is tried on a device node of the test's own (/dev/full's numbers)
  const fs::path full = dir / "full";
  if (::mknod(full.c_str(), S_IFCHR | 0666, makedev(1, 7)) != 0) GTEST_SKIP() << "mknod is not allowed here";
  expect_refused(render((dir / "f").string(), {"--no-png", "--video", full.string()}), "--video", full.string());
  EXPECT_TRUE(S_ISCHR(mode_of(full))) << "the video did not replace the node";
  fs::create_directories(dir / "g");
  fs::create_symlink(full, dir / "g" / "trajectory.csv");
  expect_refused(render((dir / "g").string()), "--out", (dir / "g" / "trajectory.csv").string());
  fs::create_directories(dir / "b");
  fs::create_symlink(full, dir / "b" / "bench.csv");
  expect_refused(bench((dir / "b").string()), "--out", (dir / "b" / "bench.csv").string());
  EXPECT_TRUE(S_ISCHR(mode_of(full)));
}

TEST_F(OutputPaths, FifoIsRefusedWithoutWaitingForAReader) {
  const fs::path fifo = dir / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  expect_refused(simulate(fifo.string()), "--out", fifo.string());
  expect_refused(render((dir / "f").string(), {"--no-png", "--video", fifo.string()}), "--video", fifo.string());
  EXPECT_TRUE(S_ISFIFO(mode_of(fifo)));
}

TEST_F(OutputPaths, FolderWhereAFileIsWanted) {
  const fs::path d = dir / "d";
  fs::create_directories(d / "inner");
  expect_refused(simulate(d.string()), "--out", d.string());
  expect_refused(render((dir / "f").string(), {"--no-png", "--video", d.string()}), "--video", d.string());
  fs::create_directories(dir / "g" / "trajectory.csv");
  expect_refused(render((dir / "g").string()), "--out", (dir / "g" / "trajectory.csv").string());
  EXPECT_TRUE(fs::is_directory(d / "inner"));
}

TEST_F(OutputPaths, FileWhereAFolderIsWanted) {
  const fs::path file = dir / "file";
  std::ofstream(file) << "keep";
  expect_refused(simulate((file / "x.csv").string()), "--out", (file / "x.csv").string());
  expect_refused(render(file.string()), "--out", file.string());
  expect_refused(render((dir / "f").string(), {"--no-png", "--video", (file / "v.mp4").string()}), "--video",
                 (file / "v.mp4").string());
  expect_refused(bench(file.string()), "--out", file.string());
  EXPECT_EQ(test::slurp(file), "keep");
}

TEST_F(OutputPaths, SymbolicLinkLoop) {
  const fs::path loop = dir / "loop";
  fs::create_symlink(loop.filename(), loop);
  expect_refused(simulate(loop.string()), "--out", loop.string());
  expect_refused(render(loop.string()), "--out", loop.string());
  expect_refused(render((dir / "f").string(), {"--no-png", "--video", loop.string()}), "--video", loop.string());
  expect_refused(bench(loop.string()), "--out", loop.string());
  EXPECT_TRUE(S_ISLNK(mode_of(loop))) << "the link is left";
}

// A link to nothing: writing through it would create its target somewhere
// the user did not name (or replace the link with a file); refused, the link
// left as it is and no target made.
TEST_F(OutputPaths, SymbolicLinkToNothing) {
  const fs::path link = dir / "dangling", target = dir / "nowhere" / "t.csv";
  fs::create_symlink(target, link);
  for (const RunResult& r : {simulate(link.string()), render(link.string()), bench(link.string())}) {
    expect_refused(r, "--out", link.string());
    EXPECT_NE(r.err.find("symbolic link to nothing"), std::string::npos) << r.err;
  }
  EXPECT_TRUE(S_ISLNK(mode_of(link))) << "the link is left";
  EXPECT_FALSE(fs::exists(dir / "nowhere"));
}

TEST_F(OutputPaths, NameTooLong) {
  const std::string name = (dir / std::string(300, 'n')).string();
  expect_refused(simulate(name + ".csv"), "--out", name);
  expect_refused(render(name), "--out", name);
  expect_refused(render((dir / "f").string(), {"--no-png", "--video", name + ".mp4"}), "--video", name);
  expect_refused(bench(name), "--out", name);
}

TEST_F(OutputPaths, ReadOnlyFileSystem) {
  const fs::path ro = dir / "ro";
  if (!mount_tmpfs(ro, "size=64k", MS_RDONLY)) GTEST_SKIP() << "mount is not allowed here";
  expect_refused(render((dir / "f").string(), {"--no-png", "--video", (ro / "v.mp4").string()}), "--video",
                 (ro / "v.mp4").string());
  expect_refused(simulate((ro / "x.csv").string()), "--out", (ro / "x.csv").string());
  expect_refused(render((ro / "frames").string()), "--out", (ro / "frames").string());
  expect_refused(bench((ro / "b").string()), "--out", (ro / "b").string());
}

// The shell's `ulimit -f`: EFBIG, exit 1 naming the file and the row, not death by SIGXFSZ.
TEST_F(OutputPaths, FileSizeLimitIsAWriteFailure) {
  const fs::path out = dir / "o.csv";
  const RunResult r = run({"simulate", test::scene_path(test::stewart), "--duration", "0.5", "--out", out.string()},
                          [] {
                            std::signal(SIGXFSZ, SIG_DFL);
                            const rlimit rl{64 * 1024, 64 * 1024};
                            setrlimit(RLIMIT_FSIZE, &rl);
                          });
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(out.string() + ": write failed at row "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
}

TEST_F(OutputPaths, FullClosedOrMissingStdoutIsExitOne) {
  const std::string scene = test::scene_path(test::shoulder);
  RunResult r = run({"inspect", scene}, [] {
    const int fd = ::open("/dev/full", O_WRONLY);
    ::dup2(fd, 1);
  });
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("stdout: write failed: No space left on device"), std::string::npos) << r.err;
  r = run({"inspect", scene}, [] {
    int p[2];
    if (::pipe(p) == 0) {
      ::close(p[0]);
      ::dup2(p[1], 1);
    }
  });
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("stdout: write failed: Broken pipe"), std::string::npos) << r.err;
  // no stdout at all: the summary line must not land in the CSV opened in its place
  const fs::path out = dir / "o.csv";
  r = simulate(out.string(), [] { ::close(1); });
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("stdout: write failed"), std::string::npos) << r.err;
  expect_whole_csv(out);
}

// [SECTION] two writers -----------------------------------------------------------

// Waits until `pid` holds a flock on `p` (/proc/locks); false after 20 s.
bool holds_lock(const fs::path& p, pid_t pid) {
  struct stat st {};
  const auto t0 = std::chrono::steady_clock::now();
  while (Seconds(std::chrono::steady_clock::now() - t0).count() < 20) {
    if (::stat(p.c_str(), &st) == 0) {
      char id[64];
      std::snprintf(id, sizeof id, " %d %02x:%02x:%lu ", pid, major(st.st_dev), minor(st.st_dev),
                    static_cast<unsigned long>(st.st_ino));
      if (test::slurp("/proc/locks").find(id) != std::string::npos) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

TEST_F(OutputPaths, SecondSimulateOfOneCsvIsRefusedNamingTheFirst) {
  const fs::path out = dir / "same.csv";
  const std::vector<std::string> args = {"simulate", test::scene_path(test::shoulder), "--duration", "3600",
                                         "--every", "100000", "--out", out.string()};
  Child first = start(args, "first");
  ASSERT_TRUE(holds_lock(out, first.pid)) << "the first run locks its CSV";
  const RunResult second = run(args, {}, 20);
  expect_refused(second, "--out", out.string());
  EXPECT_NE(second.err.find("pid " + std::to_string(first.pid)), std::string::npos) << second.err;
  ::kill(first.pid, SIGTERM);
  const RunResult r = first.wait();
  EXPECT_EQ(r.code, 130) << r.err;
  expect_whole_csv(out);
}

TEST_F(OutputPaths, SecondRenderIntoOneFolderIsRefusedNamingTheFirst) {
  const fs::path out = dir / "frames";
  const std::vector<std::string> args = {"render", test::scene_path(test::shoulder), "--out", out.string(),
                                         "--size", "64x48", "--fps", "1", "--duration", "3600"};
  Child first = start(args, "first");
  ASSERT_TRUE(holds_lock(out, first.pid)) << "the first run locks its folder";
  const RunResult second = run(args, {}, 20);
  expect_refused(second, "--out", out.string());
  EXPECT_NE(second.err.find("pid " + std::to_string(first.pid)), std::string::npos) << second.err;
}

// Two renders to one --video: each writes its own file and renames it into
// place, so the video is one of them, whole.
TEST_F(OutputPaths, TwoRendersToOneVideoLeaveAWholeVideo) {
  const fs::path mp4 = dir / "same.mp4";
  auto args = [&](const std::string& out) {
    return std::vector<std::string>{"render", test::scene_path(test::shoulder), "--out", (dir / out).string(),
                                    "--size", "64x48", "--fps", "10", "--duration", "1", "--no-png", "--video",
                                    mp4.string()};
  };
  Child a = start(args("a"), "a"), b = start(args("b"), "b");
  const RunResult ra = a.wait(), rb = b.wait();
  EXPECT_EQ(ra.code, 0) << ra.err;
  EXPECT_EQ(rb.code, 0) << rb.err;
  const test::ShellResult probe = test::shell("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                                              "stream=nb_read_frames -of csv=p=0 '" + mp4.string() + "'");
  EXPECT_EQ(probe.code, 0) << probe.out;
  EXPECT_EQ(probe.out, "11\n") << "frames t = 0 .. 1 s";
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_TRUE(e.path() == mp4 || e.is_directory()) << "nothing left beside the video: " << e.path();
}

// [SECTION] bench ------------------------------------------------------------------

TEST_F(OutputPaths, BenchJobsAreBoundedBeforeAnyOutput) {
  for (const char* jobs : {"0", "257", "100000"}) {
    SCOPED_TRACE(jobs);
    const RunResult r = bench((dir / "b").string(), {"--jobs", jobs});
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("--jobs"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "b" / "bench.csv"));
  }
}

TEST_F(OutputPaths, BenchWithABadSimdVariableWritesNothing) {
  const RunResult r = run({"bench", "--quick", "--scenarios", test::shoulder, "--out", (dir / "b").string()},
                          [] { setenv("LOOPSIM_SIMD", "bogus", 1); });
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("LOOPSIM_SIMD"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "b" / "bench.csv"));
}

TEST_F(OutputPaths, BenchStopsCleanlyOnSigterm) {
  const fs::path out = dir / "b";
  Child c = start({"bench", "--quick", "--out", out.string()}, "bench");
  const auto t0 = std::chrono::steady_clock::now();
  while (test::slurp(c.dir / "stderr.txt").find("reference") == std::string::npos &&
         Seconds(std::chrono::steady_clock::now() - t0).count() < 60)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::kill(c.pid, SIGTERM);
  const RunResult r = c.wait();
  EXPECT_EQ(r.code, 130) << r.err;
  EXPECT_NE(r.err.find((out / "bench.csv").string()), std::string::npos) << r.err;
  expect_whole_csv(out / "bench.csv");
}

// [SECTION] the viewer's outputs ----------------------------------------------------

// A scripted dump, save and screenshot into a full disk: each named on stderr,
// exit 1, and no file (not even an empty one) left under its name.
TEST_F(OutputPaths, ViewOutputsIntoAFullDiskAreExitOneAndLeaveNothing) {
  if (test::shell("command -v xvfb-run").code != 0) GTEST_SKIP() << "xvfb-run is not installed";
  const fs::path full = dir / "full";
  if (!mount_tmpfs(full, "size=64k")) GTEST_SKIP() << "mount is not allowed here";
  {
    std::ofstream filler(full / "filler");
    const std::string block(4096, 'x');
    while (filler << block && filler.flush()) {
    }
  }
  const nlohmann::json script = {
      {"clock", "frames"},
      {"fps", 60},
      {"actions", {{{"at", 0.05}, {"dump", (full / "d.json").string()}},
                   {{"at", 0.05}, {"save", (full / "s.json").string()}},
                   {{"at", 0.05}, {"screenshot", (full / "s.png").string()}},
                   {{"at", 0.1}, {"quit", true}}}}};
  std::ofstream(dir / "script.json") << script.dump();
  const test::ShellResult r = test::shell("MESA_SHADER_CACHE_DISABLE=true xvfb-run -a " + std::string(LOOPSIM_BIN) +
                                          " view " + test::scene_path(test::shoulder) + " --script " +
                                          (dir / "script.json").string() + " --out " + dir.string());
  EXPECT_EQ(r.code, 1) << r.out;
  for (const char* name : {"d.json", "s.json", "s.png"}) {
    EXPECT_NE(r.out.find((full / name).string()), std::string::npos) << name << ": " << r.out;
    EXPECT_FALSE(fs::exists(full / name)) << name;
  }
  for (const auto& e : fs::directory_iterator(full)) EXPECT_EQ(e.path().filename(), "filler") << e.path();
}

// [SECTION] warnings before a stop ------------------------------------------------------

// shoulder-coast with the actuated joints kept runs into its singularity near
// t = 3.98 s (test_cli); with every step's defect above defect_max and
// on_defect warn, the warning comes before the stop's message.
TEST_F(OutputPaths, WarningsArePrintedBeforeAStop) {
  std::ifstream in(test::scene_path("shoulder-coast"));
  nlohmann::json j = nlohmann::json::parse(in);
  j["mechanism"] = std::string(LOOPSIM_ASSETS) + "/mechanisms/planar_shoulder.json";
  j["solver"]["singular_rcond_min"] = 1e-4;
  j["solver"]["defect_max"] = 1e-300;
  const fs::path f = dir / "singular.json";
  std::ofstream(f) << j.dump(2);
  const RunResult r = run({"simulate", f.string(), "--method", "hocm", "--independent", "actuated", "--on-defect",
                           "warn", "--out", (dir / "o.csv").string()});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(count_lines(r.err), 2) << r.err;
  EXPECT_EQ(r.err.rfind("loopsim: warning: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("\nloopsim: simulation stopped: "), std::string::npos) << r.err;
}

}  // namespace
}  // namespace loopsim

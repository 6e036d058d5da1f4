// Write failures are failures: a trajectory CSV that cannot be written (a full
// disk, /dev/full, a file-size limit) gives exit 1 and a message naming the
// file and the row, never the success line; what was written stays; a video
// whose ffmpeg fails leaves no file under its final name, and the log the
// message points to holds ffmpeg's stderr.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "app/trajectory_csv.hpp"
#include "fixtures.hpp"
#include "render/frame_writer.hpp"
#include "render/video.hpp"
#include "run_loopsim.hpp"
#include "sim/error.hpp"
#include "sim/simulation.hpp"

namespace loopsim {
namespace {

namespace fs = std::filesystem;
using test::RunResult;

long count_lines(const std::string& s) { return static_cast<long>(std::count(s.begin(), s.end(), '\n')); }

class WriteFailure : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("loopsim_wf_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
           std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir);
  }
  RunResult run(const std::vector<std::string>& args, const char* path_env = nullptr,
                const std::function<void()>& in_child = {}) {
    return test::run_loopsim(args, dir, path_env, in_child);
  }
  // One line on stderr, exit 1, the file named, "write failed at row", no success line.
  void expect_write_error(const RunResult& r, const std::string& file) {
    EXPECT_EQ(r.code, 1) << r.out << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("write failed at row "), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find(" -> "), std::string::npos) << "no success line: " << r.out;
  }
  int frames_in(const fs::path& d) {
    int n = 0;
    while (fs::exists(d / render::FrameWriter::file_name(n))) ++n;
    return n;
  }
};

// [SECTION] simulate -------------------------------------------------------------

TEST_F(WriteFailure, SimulateToDevFullIsExitOne) {
  // 0.02 s: the whole CSV fits the buffer, the failure is seen at the close;
  // 0.5 s: it is seen in the stepping loop
  for (const char* duration : {"0.02", "0.5"}) {
    const RunResult r = run({"simulate", test::scene_path(test::stewart), "--duration", duration, "--out", "/dev/full"});
    expect_write_error(r, "/dev/full");
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("row 0 (the header)"), std::string::npos) << "nothing reached /dev/full: " << r.err;
  }
}

// A file-size limit fails the write midway (EFBIG), at a byte offset the test
// chooses: the rows before the one named are complete on disk, that one is cut.
TEST_F(WriteFailure, SimulateFailingMidwayKeepsTheRowsBeforeAndNamesTheRow) {
  const fs::path out = dir / "cut.csv";
  const RunResult full = run({"simulate", test::scene_path(test::stewart), "--duration", "0.5", "--out",
                              (dir / "full.csv").string()});
  ASSERT_EQ(full.code, 0) << full.err;
  const std::string whole = test::slurp(dir / "full.csv");
  const rlim_t limit = 300000;  // several buffers in, inside some row
  ASSERT_GT(whole.size(), 2 * limit);
  const RunResult r = run({"simulate", test::scene_path(test::stewart), "--duration", "0.5", "--out", out.string()},
                          nullptr, [limit] {
                            std::signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of the signal
                            const rlimit rl{limit, limit};
                            setrlimit(RLIMIT_FSIZE, &rl);
                          });
  expect_write_error(r, out.string());
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
  const std::string cut = test::slurp(out);
  ASSERT_EQ(cut.size(), limit) << "everything up to the limit is on disk";
  EXPECT_EQ(whole.compare(0, cut.size(), cut), 0) << "the rows written are the rows of a complete run";
  ASSERT_NE(cut.back(), '\n') << "the limit falls inside a row";
  // the row named is the first one that is not complete: header + (row - 1) complete rows
  const size_t at = r.err.find("write failed at row ");
  ASSERT_NE(at, std::string::npos);
  const long row = std::stol(r.err.substr(at + 20));
  EXPECT_EQ(row, count_lines(cut)) << r.err;
  // and its time is that row's time: rows count from 1 at t = 0, one per 1 ms step
  // (the partial line on disk may end inside its own t column)
  const double t = static_cast<double>(row - 1) * 1e-3;
  char expect[64];
  std::snprintf(expect, sizeof expect, "(t = %.9g s)", t);
  EXPECT_NE(r.err.find(expect), std::string::npos) << r.err << " expected " << expect;
}

// [SECTION] TrajectoryCsv itself ------------------------------------------------------

TEST(TrajectoryCsvWrite, DevFullThrowsWriteErrorNamingFileAndRow) {
  const Scene scene = test::scene(test::stewart);
  auto sim = make_simulation(scene);
  Snapshot s;
  sim->observe(s);
  // a short file: the failure is seen by close()
  {
    TrajectoryCsv csv("/dev/full", sim->dof(), sim->body_names());
    csv.write(s);
    try {
      csv.close();
      ADD_FAILURE() << "close() on /dev/full did not throw";
    } catch (const WriteError& e) {
      EXPECT_NE(std::string(e.what()).find("/dev/full: write failed at row 0 (the header): No space left on device"),
                std::string::npos)
          << e.what();
    }
    EXPECT_TRUE(csv.failed());
    EXPECT_NO_THROW(csv.close()) << "the error is thrown once";
  }
  // a long one: write() throws once the buffer is due, long before the end
  {
    TrajectoryCsv csv("/dev/full", sim->dof(), sim->body_names());
    long thrown_at = -1;
    for (long k = 0; k < 10000 && thrown_at < 0; ++k) {
      s.t = 1e-3 * static_cast<double>(k);
      try {
        csv.write(s);
      } catch (const WriteError& e) {
        thrown_at = k;
        EXPECT_NE(std::string(e.what()).find("/dev/full: write failed at row 0"), std::string::npos) << e.what();
      }
    }
    EXPECT_GE(thrown_at, 0);
    EXPECT_LT(thrown_at * 1000L, 4L * static_cast<long>(TrajectoryCsv::kBuffer)) << "rows are ~3 kB: within the first buffer";
  }
  // destroyed unclosed on /dev/full: no exception escapes the destructor
  EXPECT_NO_THROW({
    TrajectoryCsv csv("/dev/full", sim->dof(), sim->body_names());
    csv.write(s);
  });
}

TEST(TrajectoryCsvWrite, UnopenableFileIsInputError) {
  EXPECT_THROW(TrajectoryCsv("/nonexistent-dir/x.csv", 3, {"platform"}), InputError);
}

// [SECTION] render --------------------------------------------------------------------

TEST_F(WriteFailure, RenderTrajectoryCsvToDevFull) {
  const fs::path out = dir / "frames";
  fs::create_directories(out);
  fs::create_symlink("/dev/full", out / "trajectory.csv");
  const RunResult r = run({"render", test::scene_path(test::shoulder), "--out", out.string(), "--size", "160x120",
                           "--fps", "10", "--duration", "0.2"});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find((out / "trajectory.csv").string() + ": write failed at row "), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find(" -> "), std::string::npos) << "no success line: " << r.out;
  EXPECT_EQ(frames_in(out), 3) << "the frames are complete on disk";
}

// A fake ffmpeg on PATH: writes to stderr, optionally makes a truncated output
// file (its last argument), and exits 1; `read` bytes of the frames first
// (all of them when "all").
fs::path fake_ffmpeg(const fs::path& dir, const std::string& read) {
  const fs::path bin = dir / "bin";
  fs::create_directories(bin);
  const fs::path f = bin / "ffmpeg";
  std::ofstream(f) << "#!/bin/sh\n"
                   << (read == "all" ? "cat > /dev/null\n" : "head -c " + read + " > /dev/null\n")
                   << "for a; do last=$a; done\n"
                   << "printf 'not a video' > \"$last\"\n"
                   << "echo 'fake ffmpeg: encoder exploded' >&2\n"
                   << "exit 1\n";
  fs::permissions(f, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);
  return bin;
}

TEST_F(WriteFailure, FailingFfmpegLeavesNoFinishedLookingVideo) {
  // "100000": ffmpeg quits while frames are still piped (the failure is seen by
  // a pipe write); "all": it reads every frame and exits 1 (seen at the end)
  for (const std::string read : {"100000", "all"}) {
    SCOPED_TRACE(read);
    const fs::path sub = dir / ("read_" + read), out = sub / "frames", mp4 = sub / "v.mp4";
    fs::create_directories(sub);
    const std::string path_env = fake_ffmpeg(sub, read).string() + ":/usr/bin:/bin";
    std::ofstream(mp4) << "an older video";  // must not pass for this run's
    const RunResult r = run({"render", test::scene_path(test::shoulder), "--out", out.string(), "--size", "160x120",
                             "--fps", "10", "--duration", "1", "--video", mp4.string()},
                            path_env.c_str());
    EXPECT_NE(r.code, 0) << r.out << r.err;
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_FALSE(fs::exists(mp4)) << "no file under the final name";
    EXPECT_EQ(r.out.find(" -> "), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("ffmpeg"), std::string::npos) << r.err;
    const fs::path log = out / "ffmpeg.log";
    EXPECT_NE(r.err.find(log.string()), std::string::npos) << "the message points to the log: " << r.err;
    EXPECT_NE(test::slurp(log).find("fake ffmpeg: encoder exploded"), std::string::npos)
        << "the log holds ffmpeg's stderr: " << test::slurp(log);
    // what ffmpeg made is only ever the .partial file, and the message says so
    const fs::path partial = sub / "v.mp4.partial";
    if (fs::exists(partial)) EXPECT_NE(r.err.find(partial.string()), std::string::npos) << r.err;
    else EXPECT_NE(r.err.find("no video was written"), std::string::npos) << r.err;
  }
}

TEST_F(WriteFailure, VideoToAnUnwritablePlace) {
  ASSERT_FALSE(render::find_ffmpeg().empty()) << "ffmpeg is not on PATH (scripts/deps.sh installs it)";
  // /dev/full is not a directory: ffmpeg cannot create the file
  const RunResult r = run({"render", test::scene_path(test::shoulder), "--out", (dir / "f").string(), "--size",
                           "160x120", "--fps", "10", "--duration", "1", "--video", "/dev/full/v.mp4"});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_FALSE(fs::exists("/dev/full/v.mp4.partial"));
  EXPECT_NE(r.err.find("ffmpeg"), std::string::npos) << r.err;
  EXPECT_FALSE(test::slurp(dir / "f" / "ffmpeg.log").empty()) << "ffmpeg's complaint is in the log";
}

TEST_F(WriteFailure, SuccessfulVideoIsRenamedIntoPlace) {
  ASSERT_FALSE(render::find_ffmpeg().empty()) << "ffmpeg is not on PATH (scripts/deps.sh installs it)";
  const fs::path mp4 = dir / "v.mp4";
  const RunResult r = run({"render", test::scene_path(test::shoulder), "--out", (dir / "f").string(), "--size",
                           "160x120", "--fps", "10", "--duration", "0.3", "--video", mp4.string(), "--no-png"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(mp4));
  EXPECT_GT(fs::file_size(mp4), 0u);
  EXPECT_FALSE(fs::exists(dir / "v.mp4.partial"));
}

}  // namespace
}  // namespace loopsim

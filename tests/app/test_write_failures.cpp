// Write failures are failures: a trajectory CSV that cannot be written (a full
// disk, a file-size limit) gives exit 1 and a message naming the file and the
// row, never the success line; what was written stays; a video whose ffmpeg
// fails leaves no file under its final name, and the log the message points to
// holds ffmpeg's stderr. A full disk is a small tmpfs filled up (skipped where
// mount is not allowed); /dev/full itself is refused as an output
// (test_output_paths). A row with a non-finite cell is never written.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>

#include "app/trajectory_csv.hpp"
#include "fixtures.hpp"
#include "render/output/frame_writer.hpp"
#include "render/output/video.hpp"
#include "run_loopsim.hpp"
#include "sim/model/error.hpp"
#include "sim/step/simulation.hpp"

namespace loopsim {
namespace {

namespace fs = std::filesystem;
using test::RunResult;

long count_lines(const std::string& s) { return static_cast<long>(std::count(s.begin(), s.end(), '\n')); }

class WriteFailure : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = loopsim::test::fresh_test_dir("loopsim_wf");
  }
  void TearDown() override {
    if (full_disk_) ::umount2(full_disk_->c_str(), MNT_DETACH);
    if (!HasFailure()) fs::remove_all(dir);
  }
  // A tmpfs of 64 KiB, filled up: every write into it fails with ENOSPC.
  std::optional<fs::path> full_disk_;
  bool mount_full_disk() {
    const fs::path at = dir / "full";
    fs::create_directories(at);
    if (::mount("tmpfs", at.c_str(), "tmpfs", 0, "size=64k") != 0) return false;
    full_disk_ = at;
    const int fd = ::open((at / "filler").c_str(), O_WRONLY | O_CREAT, 0644);
    const std::vector<char> block(4096, 'x');
    while (::write(fd, block.data(), block.size()) > 0) {
    }
    ::close(fd);
    return true;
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
  // The unfinished videos (NAME.<pid>.partial) in `d`.
  std::vector<fs::path> partials(const fs::path& d) {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(d))
      if (e.path().extension() == ".partial") out.push_back(e.path());
    return out;
  }
  int frames_in(const fs::path& d) {
    int n = 0;
    while (fs::exists(d / render::FrameWriter::file_name(n))) ++n;
    return n;
  }
};

// [SECTION] simulate -------------------------------------------------------------

TEST_F(WriteFailure, SimulateToAFullDiskIsExitOne) {
  if (!mount_full_disk()) GTEST_SKIP() << "mount is not allowed here";
  // 0.02 s: the whole CSV fits the buffer, the failure is seen at the close;
  // 0.5 s: it is seen in the stepping loop
  for (const char* duration : {"0.02", "0.5"}) {
    const std::string out = (*full_disk_ / "o.csv").string();
    const RunResult r = run({"simulate", test::scene_path(test::stewart), "--duration", duration, "--out", out});
    expect_write_error(r, out);
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("row 0 (the header)"), std::string::npos) << "nothing reached the disk: " << r.err;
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

TEST_F(WriteFailure, TrajectoryCsvOnAFullDiskThrowsWriteErrorNamingFileAndRow) {
  if (!mount_full_disk()) GTEST_SKIP() << "mount is not allowed here";
  const std::string full = (*full_disk_ / "t.csv").string();
  const Scene scene = test::scene(test::stewart);
  auto sim = make_simulation(scene);
  Snapshot s;
  sim->observe(s);
  // a short file: the failure is seen by close()
  {
    TrajectoryCsv csv(full, sim->dof(), sim->body_names());
    csv.write(s);
    try {
      csv.close();
      ADD_FAILURE() << "close() on a full disk did not throw";
    } catch (const WriteError& e) {
      EXPECT_NE(std::string(e.what()).find(full + ": write failed at row 0 (the header): No space left on device"),
                std::string::npos)
          << e.what();
    }
    EXPECT_TRUE(csv.failed());
    EXPECT_NO_THROW(csv.close()) << "the error is thrown once";
  }
  // a long one: write() throws once the buffer is due, long before the end
  {
    TrajectoryCsv csv(full, sim->dof(), sim->body_names());
    long thrown_at = -1;
    for (long k = 0; k < 10000 && thrown_at < 0; ++k) {
      s.t = 1e-3 * static_cast<double>(k);
      try {
        csv.write(s);
      } catch (const WriteError& e) {
        thrown_at = k;
        EXPECT_NE(std::string(e.what()).find(full + ": write failed at row 0"), std::string::npos) << e.what();
      }
    }
    EXPECT_GE(thrown_at, 0);
    EXPECT_LT(thrown_at * 1000L, 4L * static_cast<long>(TrajectoryCsv::kBuffer)) << "rows are ~3 kB: within the first buffer";
  }
  // destroyed unclosed on a full disk: no exception escapes the destructor
  EXPECT_NO_THROW({
    TrajectoryCsv csv(full, sim->dof(), sim->body_names());
    csv.write(s);
  });
}

TEST(TrajectoryCsvWrite, UnopenableFileIsInputError) {
  EXPECT_THROW(TrajectoryCsv("/nonexistent-dir/x.csv", 3, {"platform"}), InputError);
}

TEST(TrajectoryCsvWrite, DeviceNodeIsRefusedUntouched) {
  EXPECT_THROW(TrajectoryCsv("/dev/full", 3, {"platform"}), InputError);
  struct stat st {};
  ASSERT_EQ(::stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

// A non-finite cell stops the run (SimulationError, exit 3) naming the time
// and the column; the rows before it stay, complete.
TEST_F(WriteFailure, NonFiniteCellIsNeverWritten) {
  const Scene scene = test::scene(test::stewart);
  auto sim = make_simulation(scene);
  Snapshot s;
  sim->observe(s);
  const std::string path = (dir / "t.csv").string();
  {
    TrajectoryCsv csv(path, sim->dof(), sim->body_names());
    csv.write(s);
    s.t = 0.25;
    s.energy = std::numeric_limits<double>::infinity();
    try {
      csv.write(s);
      ADD_FAILURE() << "a row with energy = inf was accepted";
    } catch (const SimulationError& e) {
      EXPECT_EQ(std::string(e.what()), path + ": t = 0.25 s: diverged: column 'energy' is not finite");
    }
    s.energy = 0;
    s.closure_pos = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(csv.write(s), SimulationError);
    EXPECT_EQ(csv.rows(), 1);
    csv.close();
  }
  const std::string text = test::slurp(path);
  EXPECT_EQ(count_lines(text), 2) << "the header and the t = 0 row";
  EXPECT_EQ(text.find("inf"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
}

// [SECTION] render --------------------------------------------------------------------

TEST_F(WriteFailure, RenderTrajectoryCsvToAFullDisk) {
  if (!mount_full_disk()) GTEST_SKIP() << "mount is not allowed here";
  const fs::path out = dir / "frames";
  fs::create_directories(out);
  std::ofstream(*full_disk_ / "t.csv").close();  // an empty file fits; its first write does not
  fs::create_symlink(*full_disk_ / "t.csv", out / "trajectory.csv");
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
    const std::vector<fs::path> left = partials(sub);
    ASSERT_LE(left.size(), 1u);
    if (!left.empty()) {
      EXPECT_EQ(left[0].filename().string().rfind("v.mp4.", 0), 0u) << left[0];
      EXPECT_NE(r.err.find(left[0].string()), std::string::npos) << r.err;
    } else {
      EXPECT_NE(r.err.find("no video was written"), std::string::npos) << r.err;
    }
  }
}

// A place no file can be created in is refused before any work (exit 2).
TEST_F(WriteFailure, VideoToAnUnwritablePlace) {
  ASSERT_FALSE(render::find_ffmpeg().empty()) << "ffmpeg is not on PATH (scripts/deps.sh installs it)";
  const RunResult r = run({"render", test::scene_path(test::shoulder), "--out", (dir / "f").string(), "--size",
                           "160x120", "--fps", "10", "--duration", "1", "--video", "/dev/full/v.mp4"});
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--video: '/dev/full/v.mp4'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "f" / "trajectory.csv")) << "nothing was done";
}

TEST_F(WriteFailure, SuccessfulVideoIsRenamedIntoPlace) {
  ASSERT_FALSE(render::find_ffmpeg().empty()) << "ffmpeg is not on PATH (scripts/deps.sh installs it)";
  const fs::path mp4 = dir / "v.mp4";
  const RunResult r = run({"render", test::scene_path(test::shoulder), "--out", (dir / "f").string(), "--size",
                           "160x120", "--fps", "10", "--duration", "0.3", "--video", mp4.string(), "--no-png"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(mp4));
  EXPECT_GT(fs::file_size(mp4), 0u);
  EXPECT_TRUE(partials(dir).empty());
}

}  // namespace
}  // namespace loopsim

// Running the built loopsim binary (LOOPSIM_BIN) from a test: stdout and
// stderr to files in a directory, optionally another PATH and a hook that runs
// in the child before exec (resource limits, signal dispositions).
#pragma once

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace loopsim::test {

struct RunResult {
  int code = -1;  // exit status, or 128 + signal
  std::string out, err;
};

// An empty folder of the running test's own: TMPDIR/PREFIX_<test name>_<pid>.
inline std::filesystem::path fresh_test_dir(const std::string& prefix) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      (prefix + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Starts loopsim with `args`; stdout and stderr go to dir/stdout.txt, dir/stderr.txt.
inline pid_t spawn_loopsim(const std::vector<std::string>& args, const std::filesystem::path& dir,
                           const char* path_env = nullptr, const std::function<void()>& in_child = {}) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int out = open((dir / "stdout.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open((dir / "stderr.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(out, 1);
    dup2(err, 2);
    if (path_env) setenv("PATH", path_env, 1);
    if (in_child) in_child();
    std::vector<char*> argv{const_cast<char*>(LOOPSIM_BIN)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(LOOPSIM_BIN, argv.data());
    _exit(127);
  }
  return pid;
}

inline RunResult wait_loopsim(pid_t pid, const std::filesystem::path& dir) {
  int status = 0;
  waitpid(pid, &status, 0);
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(dir / "stdout.txt");
  r.err = slurp(dir / "stderr.txt");
  return r;
}

inline RunResult run_loopsim(const std::vector<std::string>& args, const std::filesystem::path& dir,
                             const char* path_env = nullptr, const std::function<void()>& in_child = {}) {
  return wait_loopsim(spawn_loopsim(args, dir, path_env, in_child), dir);
}

// A per-test scratch directory under the temp dir, removed when the test passed.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix) {
    path_ = std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  const std::filesystem::path& path() const { return path_; }
  void remove() { std::filesystem::remove_all(path_); }

 private:
  std::filesystem::path path_;
};

// A numeric CSV: its header's names into `header`, the rows as numbers.
inline std::vector<std::vector<double>> csv_rows(const std::filesystem::path& p, std::vector<std::string>& header) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) header.push_back(c);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::vector<double> r;
    for (std::string c; std::getline(ls, c, ',');) r.push_back(std::stod(c));
    rows.push_back(r);
  }
  return rows;
}

}  // namespace loopsim::test

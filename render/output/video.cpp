#include "render/output/video.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "sim/model/error.hpp"
#include "sim/io/output_file.hpp"

extern char** environ;

namespace loopsim::render {
namespace {
// what a failure leaves: the unfinished file, or nothing
std::string leftover(const std::string& partial) {
  return ::access(partial.c_str(), F_OK) == 0 ? "the unfinished video is left as " + partial : "no video was written";
}
}  // namespace

std::string find_ffmpeg() {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    const std::string f = dir + "/ffmpeg";
    if (::access(f.c_str(), X_OK) == 0) return f;
  }
  return "";
}

VideoPipe::VideoPipe(const std::string& ffmpeg, const std::string& path, int width, int height, double fps,
                     const std::string& log_path)
    : path_(output_target(path)), log_path_(log_path) {
  ::signal(SIGPIPE, SIG_IGN);  // a dead ffmpeg shows as EPIPE on write, not as a killed loopsim
  check_replaceable("", path_);
  partial_ = path_ + "." + std::to_string(::getpid()) + ".partial";
  struct stat st;
  if (::lstat(partial_.c_str(), &st) == 0 && S_ISREG(st.st_mode)) ::unlink(partial_.c_str());  // a dead run's
  const int made = ::open(partial_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (made < 0) {
    const int err = errno;
    throw InputError(partial_ + ": cannot create: " + std::strerror(err));
  }
  ::close(made);
  // an older video of that name must not pass for this run's (it appears only on success)
  if (::lstat(path_.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::unlink(path_.c_str()) != 0 && errno != ENOENT) {
    const int err = errno;
    ::unlink(partial_.c_str());
    throw std::runtime_error(path_ + ": cannot replace the older video: " + std::strerror(err));
  }
  int log_fd = -1;
  try {
    log_fd = open_in_place(log_path, false);
  } catch (...) {
    ::unlink(partial_.c_str());
    throw;
  }
  int fds[2];
  if (::pipe(fds) != 0) {
    const int err = errno;
    ::close(log_fd);
    throw std::runtime_error(std::string("pipe: ") + std::strerror(err));
  }
  ::fcntl(fds[1], F_SETFD, FD_CLOEXEC);
  char size[32], rate[32];
  std::snprintf(size, sizeof size, "%dx%d", width, height);
  std::snprintf(rate, sizeof rate, "%.6g", fps);
  // yuv420p needs even sizes: pad by one pixel where needed
  std::vector<std::string> args = {ffmpeg, "-hide_banner", "-loglevel", "error", "-nostdin", "-y",
                                   "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", size, "-r", rate, "-i", "pipe:0",
                                   "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264",
                                   "-preset", "veryfast", "-crf", "20", "-pix_fmt", "yuv420p",
                                   "-movflags", "+faststart", "-f", "mp4", partial_};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[0], 0);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  posix_spawn_file_actions_adddup2(&fa, log_fd, 1);
  posix_spawn_file_actions_adddup2(&fa, log_fd, 2);
  posix_spawnattr_t at;
  posix_spawnattr_init(&at);
  posix_spawnattr_setflags(&at, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF);
  posix_spawnattr_setpgroup(&at, 0);
  sigset_t def;
  sigemptyset(&def);
  sigaddset(&def, SIGPIPE);
  sigaddset(&def, SIGINT);
  sigaddset(&def, SIGTERM);
  posix_spawnattr_setsigdefault(&at, &def);
  const int rc = posix_spawn(&pid_, ffmpeg.c_str(), &fa, &at, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&at);
  ::close(fds[0]);
  ::close(log_fd);
  if (rc != 0) {
    ::close(fds[1]);
    ::unlink(partial_.c_str());
    throw std::runtime_error(ffmpeg + ": cannot start: " + std::strerror(rc));
  }
  fd_ = fds[1];
}

VideoPipe::~VideoPipe() {
  // not finished: whatever ffmpeg made stays NAME.partial
  if (!finished_) {
    finished_ = true;
    wait_ffmpeg();
  }
}

void VideoPipe::write(const void* data, std::size_t bytes) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd_, p, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      broken_ = true;
      throw std::runtime_error("ffmpeg stopped taking frames after " + std::to_string(frames_) + " (see " + log_path_ +
                               "; " + leftover(partial_path()) + ")");
    }
    p += n;
    bytes -= static_cast<std::size_t>(n);
  }
  ++frames_;
}

int VideoPipe::wait_ffmpeg() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  int status = 0;
  if (pid_ > 0)
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  pid_ = -1;
  return status;
}

void VideoPipe::finish() {
  if (finished_) return;
  finished_ = true;
  const int status = wait_ffmpeg();
  std::string why;
  if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0))
    why = WIFEXITED(status) ? "ffmpeg failed (exit status " + std::to_string(WEXITSTATUS(status)) + ")"
                            : "ffmpeg was killed (signal " + std::to_string(WIFSIGNALED(status) ? WTERMSIG(status) : -1) + ")";
  else if (broken_)
    why = "ffmpeg stopped taking frames after " + std::to_string(frames_);
  if (!why.empty())
    throw std::runtime_error(why + "; see " + log_path_ + "; " + leftover(partial_path()));
  publish(partial_, path_);
}

}  // namespace loopsim::render

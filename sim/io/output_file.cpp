#include "sim/io/output_file.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/model/error.hpp"

namespace loopsim {
namespace {

[[noreturn]] void refuse(const std::string& flag, const std::string& path, const std::string& why) {
  throw InputError((flag.empty() ? "" : flag + ": ") + "'" + path + "': " + why);
}

std::string kind_of(mode_t m) {
  if (S_ISDIR(m)) return "a folder";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  if (S_ISLNK(m)) return "a symbolic link";
  return "not a regular file";
}

std::string parent_of(const std::string& path) {
  const std::string p = std::filesystem::path(path).parent_path().string();
  return p.empty() ? "." : p;
}

// A file can be created in `dir` (a read-only file system, a folder without
// write permission fail here even as root where the kernel says so).
void probe_dir(const std::string& flag, const std::string& path, const std::string& dir) {
  const std::string probe = dir + "/.loopsim-probe." + std::to_string(::getpid());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  const int err = errno;
  if (fd < 0 && err != EEXIST) refuse(flag, path, "cannot create a file in '" + dir + "': " + std::strerror(err));
  if (fd >= 0) {
    ::close(fd);
    ::unlink(probe.c_str());
  }
}

// "pid N" of the process holding a flock on `fd`'s file, from /proc/locks.
std::string lock_holder(int fd) {
  struct stat st;
  if (::fstat(fd, &st) != 0) return "another process";
  char id[64];
  std::snprintf(id, sizeof id, "%02x:%02x:%lu", major(st.st_dev), minor(st.st_dev),
                static_cast<unsigned long>(st.st_ino));
  std::ifstream locks("/proc/locks");
  std::string line;
  while (std::getline(locks, line)) {
    std::istringstream ss(line);
    std::string n, type, mode, rw, pid, where;
    ss >> n >> type;
    if (type == "->") continue;  // a waiter
    ss >> mode >> rw >> pid >> where;
    if (type == "FLOCK" && where == id && pid != std::to_string(::getpid())) return "another process (pid " + pid + ")";
  }
  return "another process";
}

void take_lock(int fd, const std::string& flag, const std::string& path) {
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return;
  const int err = errno;
  const std::string who = err == EWOULDBLOCK ? lock_holder(fd) : "";
  ::close(fd);
  if (err == EWOULDBLOCK) refuse(flag, path, "is being written by " + who);
  refuse(flag, path, std::string("cannot lock: ") + std::strerror(err));
}

}  // namespace

std::string output_target(const std::string& path) {
  struct stat st;
  if (::lstat(path.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return path;
  char buf[PATH_MAX];
  return ::realpath(path.c_str(), buf) ? std::string(buf) : path;
}

void check_output_file(const std::string& flag, const std::string& path, bool make_parent) {
  if (path.empty()) throw InputError(flag + ": an empty path");
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode)) refuse(flag, path, "is " + kind_of(st.st_mode) + ", not a regular file");
    probe_dir(flag, path, parent_of(output_target(path)));
    return;
  }
  if (errno != ENOENT) refuse(flag, path, std::strerror(errno));
  if (::lstat(path.c_str(), &st) == 0) refuse(flag, path, "is a symbolic link to nothing");
  const std::string dir = parent_of(path);
  if (make_parent) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) refuse(flag, path, "cannot create the folder '" + dir + "': " + ec.message());
  }
  if (::stat(dir.c_str(), &st) != 0) {
    const int err = errno;
    refuse(flag, path, "folder '" + dir + "': " + std::strerror(err));
  }
  if (!S_ISDIR(st.st_mode)) refuse(flag, path, "'" + dir + "' is " + kind_of(st.st_mode) + ", not a folder");
  probe_dir(flag, path, dir);
}

void check_output_dir(const std::string& flag, const std::string& path) {
  if (path.empty()) throw InputError(flag + ": an empty path");
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    if (errno != ENOENT) refuse(flag, path, std::strerror(errno));
    if (::lstat(path.c_str(), &st) == 0) refuse(flag, path, "is a symbolic link to nothing");
    std::error_code ec;
    std::filesystem::create_directories(path, ec);
    if (ec) refuse(flag, path, "cannot create the folder: " + ec.message());
    if (::stat(path.c_str(), &st) != 0) refuse(flag, path, std::strerror(errno));
  }
  if (!S_ISDIR(st.st_mode)) refuse(flag, path, "is " + kind_of(st.st_mode) + ", not a folder");
  probe_dir(flag, path, path);
}

void check_replaceable(const std::string& flag, const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode)) refuse(flag, path, "is " + kind_of(st.st_mode) + ", not a regular file");
  } else if (errno != ENOENT) {
    refuse(flag, path, std::strerror(errno));
  } else if (::lstat(path.c_str(), &st) == 0) {
    refuse(flag, path, "is a symbolic link to nothing");
  }
}

int open_in_place(const std::string& path, bool lock, const std::string& flag) {
  struct stat st;
  // never open a non-regular file: opening a device can act by itself
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    refuse(flag, path, "is " + kind_of(st.st_mode) + ", not a regular file");
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_NONBLOCK | O_NOCTTY | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int err = errno;
    refuse(flag, path, std::string("cannot write: ") + std::strerror(err));
  }
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {  // swapped in since the stat
    ::close(fd);
    refuse(flag, path, "is not a regular file");
  }
  if (lock) take_lock(fd, flag, path);
  if (::ftruncate(fd, 0) != 0) {
    const int err = errno;
    ::close(fd);
    refuse(flag, path, std::string("cannot truncate: ") + std::strerror(err));
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  return fd;
}

TempFile create_temp_beside(const std::string& target) {
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path p(target);
  const std::string dir = parent_of(target);
  const std::string name = p.filename().string().substr(0, 200);  // room for the suffix within NAME_MAX
  for (int attempt = 0; attempt < 100; ++attempt) {
    TempFile t;
    t.path = dir + "/." + name + "." + std::to_string(::getpid()) + "." + std::to_string(counter++) + ".tmp";
    t.fd = ::open(t.path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (t.fd >= 0) return t;
    if (errno != EEXIST) break;  // EEXIST: left by an earlier process of the same pid
  }
  const int err = errno;
  throw InputError("'" + target + "': cannot create a temporary file in '" + dir + "': " + std::strerror(err));
}

void write_all(int fd, const void* data, std::size_t n, const std::string& name) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const int err = w < 0 ? errno : ENOSPC;
      throw WriteError(name + ": write failed: " + std::strerror(err));
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

void close_checked(int fd, const std::string& name, bool sync) {
  const int s = sync ? ::fsync(fd) : 0;
  const int err = errno;
  const int c = ::close(fd);
  const int close_err = errno;
  if (s != 0) throw WriteError(name + ": write failed at fsync: " + std::strerror(err));
  if (c != 0) throw WriteError(name + ": write failed at close: " + std::strerror(close_err));
}

void publish(const std::string& temp, const std::string& target) {
  struct stat st;
  if (::lstat(target.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    ::unlink(temp.c_str());
    refuse("", target, "is " + kind_of(st.st_mode) + ", not a regular file: not replaced");
  }
  if (std::rename(temp.c_str(), target.c_str()) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    throw WriteError(target + ": cannot rename into place: " + std::strerror(err));
  }
}

void write_file_atomic(const std::string& path, const void* data, std::size_t n, bool sync) {
  const std::string target = output_target(path);
  const TempFile t = create_temp_beside(target);
  try {
    try {
      write_all(t.fd, data, n, path);
    } catch (...) {
      ::close(t.fd);
      throw;
    }
    close_checked(t.fd, path, sync);
  } catch (...) {
    ::unlink(t.path.c_str());
    throw;
  }
  publish(t.path, target);
}

DirLock::DirLock(const std::string& flag, const std::string& dir) {
  fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd_ < 0) {
    const int err = errno;
    refuse(flag, dir, std::string("cannot open the folder: ") + std::strerror(err));
  }
  take_lock(fd_, flag, dir);
}

DirLock::~DirLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace loopsim

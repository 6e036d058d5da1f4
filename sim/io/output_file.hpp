// Output files that never replace anything but a regular file, for every
// command and front end. It lives in sim/, the one library that app/ (the
// commands, the viewer) and render/ (frames, video) both link, beside
// error.hpp whose error types it throws.
//
// - check_output_file / check_output_dir: before any work, a path the command
//   will write. A file must be absent or a regular file (symbolic links
//   followed), in a folder where a file can be created; a folder must be one
//   (created if missing) that a file can be created in. Anything else (a
//   device, FIFO, socket, a folder where a file is wanted or the reverse, a
//   name too long, a symbolic link loop, a read-only file system) is
//   InputError "FLAG: 'PATH': why" (exit 2).
// - Written in place (a CSV whose rows must survive a stop): open_in_place
//   opens only a regular file and truncates it only after taking its lock.
// - Written whole: write_file_atomic writes a private temporary beside the
//   target (".NAME.<pid>.<n>.tmp", created with O_EXCL) and renames it over
//   the target only if that is then a regular file or nothing.
// - Two writers: an exclusive flock on the file (open_in_place) or the folder
//   (DirLock); the second is InputError naming the holder's pid.
#pragma once

#include <cstddef>
#include <string>

namespace loopsim {

// `make_parent`: a missing folder above the file is created.
void check_output_file(const std::string& flag, const std::string& path, bool make_parent = false);
void check_output_dir(const std::string& flag, const std::string& path);  // created if missing
// Only the kind: absent or a regular file (for the many files of a checked folder).
void check_replaceable(const std::string& flag, const std::string& path);

// Where a write to `path` lands: a symbolic link's target, else `path`.
std::string output_target(const std::string& path);

// A regular file opened for writing (created if missing), locked when `lock`,
// then truncated; throws InputError (prefixed with `flag` when given).
int open_in_place(const std::string& path, bool lock, const std::string& flag = "");

struct TempFile {
  int fd = -1;
  std::string path;
};
// Created exclusively beside `target`; throws InputError.
TempFile create_temp_beside(const std::string& target);
// write(2) until done, then close(2), both checked; WriteError naming `name`.
void write_all(int fd, const void* data, std::size_t n, const std::string& name);
void close_checked(int fd, const std::string& name, bool sync = false);
// Renames `temp` over `target` if that is a regular file or nothing; otherwise
// (or if the rename fails) removes `temp` and throws (InputError, WriteError).
void publish(const std::string& temp, const std::string& target);
// All three; the temporary is removed on any failure. `sync`: fsync first.
void write_file_atomic(const std::string& path, const void* data, std::size_t n, bool sync = false);
inline void write_file_atomic(const std::string& path, const std::string& text, bool sync = false) {
  write_file_atomic(path, text.data(), text.size(), sync);
}

// An exclusive lock on a folder, held while this lives.
class DirLock {
 public:
  DirLock(const std::string& flag, const std::string& dir);
  ~DirLock();
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace loopsim

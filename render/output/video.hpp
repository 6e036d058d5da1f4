// A pipe into ffmpeg that makes an H.264 MP4 (yuv420p, so that any player
// opens it) from top-down RGB frames. ffmpeg runs in its own process group, so
// a Ctrl-C in the terminal reaches loopsim only: loopsim then closes the pipe
// and ffmpeg finishes a valid file with the frames it got.
//
// ffmpeg writes NAME.<pid>.partial, a file this process created exclusively
// (any old NAME, if a regular file, is removed at the start); finish() renames
// it to NAME only when ffmpeg exited 0 and took every frame written to the
// pipe, and only over a regular file or nothing (sim/io/output_file.hpp), so two
// runs writing one NAME each leave a whole video. Otherwise the .partial file
// stays (a failed finish() says so) and NAME does not exist: no unplayable
// file looks finished. ffmpeg's stdout and stderr go to the log file (a
// regular file). A symbolic link NAME is written through to its target.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <sys/types.h>

namespace loopsim::render {

// The ffmpeg executable on PATH, or "" if there is none.
std::string find_ffmpeg();

class VideoPipe {
 public:
  // Starts `ffmpeg` writing partial_path(); its messages go to `log_path`.
  // Throws InputError when either cannot be created.
  VideoPipe(const std::string& ffmpeg, const std::string& path, int width, int height, double fps,
            const std::string& log_path);
  ~VideoPipe();
  VideoPipe(const VideoPipe&) = delete;
  VideoPipe& operator=(const VideoPipe&) = delete;

  void write(const void* rgb, std::size_t bytes);  // one frame; throws std::runtime_error if ffmpeg is gone
  // Closes the pipe, waits for ffmpeg and renames the video into place; throws
  // std::runtime_error (naming the log and the .partial file) on failure.
  void finish();
  long frames() const { return frames_; }
  const std::string& path() const { return path_; }
  const std::string& partial_path() const { return partial_; }

 private:
  std::string path_, partial_, log_path_;
  pid_t pid_ = -1;
  int fd_ = -1;
  long frames_ = 0;
  bool finished_ = false, broken_ = false;  // broken_: a frame could not be piped
  int wait_ffmpeg();                          // closes the pipe, reaps ffmpeg, its wait status
};

}  // namespace loopsim::render

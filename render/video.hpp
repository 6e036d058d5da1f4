// A pipe into ffmpeg that makes an H.264 MP4 (yuv420p, so that any player
// opens it) from top-down RGB frames. ffmpeg runs in its own process group, so
// a Ctrl-C in the terminal reaches loopsim only: loopsim then closes the pipe
// and ffmpeg finishes a valid file with the frames it got.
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
  // Starts `ffmpeg` writing `path`; its messages go to `log_path`.
  VideoPipe(const std::string& ffmpeg, const std::string& path, int width, int height, double fps,
            const std::string& log_path);
  ~VideoPipe();
  VideoPipe(const VideoPipe&) = delete;
  VideoPipe& operator=(const VideoPipe&) = delete;

  void write(const void* rgb, std::size_t bytes);  // one frame; throws std::runtime_error if ffmpeg is gone
  void finish();                                    // closes the pipe, waits for ffmpeg, throws on failure
  long frames() const { return frames_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_, log_path_;
  pid_t pid_ = -1;
  int fd_ = -1;
  long frames_ = 0;
  bool finished_ = false;
};

}  // namespace loopsim::render

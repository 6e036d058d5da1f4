// Finishes and writes frames on worker threads, so that anti-aliasing and
// PNG encoding do not stall the renderer: each worker takes a frame, finishes
// it (postprocess.hpp), encodes DIR/frame_00012.png (if PNGs are wanted) and
// then, in frame order, renames it into place and hands it to the video pipe.
//
// - The queue is bounded: push() blocks while `capacity` frames wait.
// - Every PNG appears complete: written to a temporary file of this process
//   first (.NAME.<pid>.<n>.tmp, created exclusively), then renamed, and only
//   over a regular file or nothing (sim/io/output_file.hpp).
// - Frames appear in order: frame k is renamed (and piped) only after frame
//   k-1, so the files on disk are always frame_00000 .. frame_K without gaps,
//   whenever the process stops.
// - finish() writes what is queued and joins; the first failure (disk full, a
//   missing directory, ffmpeg gone) is thrown as std::runtime_error by push()
//   or finish().
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "render/output/frame.hpp"
#include "render/output/image.hpp"
#include "render/output/video.hpp"

namespace loopsim::render {

class FrameWriter {
 public:
  // png_dir empty: no PNGs; video null: no video (not owned; finish it after this).
  FrameWriter(std::string png_dir, VideoPipe* video, int threads, int capacity,
              PngCompression png = PngCompression::Fast);
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  void push(std::shared_ptr<Frame> frame);  // frame indices must be consecutive
  void finish();
  long written() const { return written_.load(); }
  // Worker CPU time summed over the threads, s: finishing (flip, FXAA), PNG
  // encoding, writing and piping (the time ffmpeg itself takes is not in it).
  struct Times {
    double finish = 0, encode = 0, write = 0;
  };
  Times times() const;
  long png_bytes() const { return bytes_.load(); }
  static std::string file_name(long index);  // "frame_00012.png"

 private:
  void work();
  void fail(const std::string& what);

  std::string dir_;
  VideoPipe* video_;
  PngCompression png_;
  int capacity_;
  std::vector<std::thread> workers_;
  mutable std::mutex mutex_;
  std::condition_variable not_empty_, not_full_, committed_cv_;
  std::deque<std::shared_ptr<Frame>> queue_;
  bool closing_ = false, failed_ = false;
  long next_commit_ = -1;  // index of the next frame to put into place
  std::string error_;
  std::atomic<long> written_{0}, bytes_{0};
  Times times_;
};

}  // namespace loopsim::render

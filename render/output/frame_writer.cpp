#include "render/output/frame_writer.hpp"

#include <unistd.h>

#include <cerrno>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "render/output/image.hpp"
#include "sim/io/output_file.hpp"

namespace loopsim::render {
namespace {
// CPU time of the calling thread, s: what a stage costs, whatever else runs on the cores
double thread_cpu() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
}  // namespace

std::string FrameWriter::file_name(long index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%05ld.png", index);
  return buf;
}

FrameWriter::FrameWriter(std::string dir, VideoPipe* video, int threads, int capacity, PngCompression png)
    : dir_(std::move(dir)), video_(video), png_(png), capacity_(std::max(1, capacity)) {
  for (int i = 0; i < std::max(1, threads); ++i) workers_.emplace_back([this] { work(); });
}

FrameWriter::~FrameWriter() {
  try {
    finish();
  } catch (...) {
  }
}

void FrameWriter::push(std::shared_ptr<Frame> frame) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (next_commit_ < 0) next_commit_ = frame->index;
  not_full_.wait(lock, [this] { return static_cast<int>(queue_.size()) < capacity_ || failed_; });
  if (failed_) throw std::runtime_error(error_);
  queue_.push_back(std::move(frame));
  not_empty_.notify_one();
}

void FrameWriter::finish() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  not_empty_.notify_all();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
  std::lock_guard<std::mutex> lock(mutex_);
  if (failed_) throw std::runtime_error(error_);
}

FrameWriter::Times FrameWriter::times() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return times_;
}

void FrameWriter::fail(const std::string& what) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!failed_) error_ = what;
  failed_ = true;
  queue_.clear();
  not_full_.notify_all();
  committed_cv_.notify_all();
}

void FrameWriter::work() {
  for (;;) {
    std::shared_ptr<Frame> f;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      not_empty_.wait(lock, [this] { return !queue_.empty() || closing_ || failed_; });
      if (failed_ || queue_.empty()) return;
      f = std::move(queue_.front());
      queue_.pop_front();
      not_full_.notify_one();
    }
    const std::string path = dir_.empty() ? "" : dir_ + "/" + file_name(f->index);
    std::string tmp;
    try {
      double t0 = thread_cpu();
      for (int y = 0; y < f->height; ++y) f->rgb[f->stride() * y] = 0;  // PNG filter "none"
      finish_frame(f->rgba.data(), f->width, f->height, f->fxaa, f->keep, f->rgb.data() + 1, f->stride());
      const double t_finish = thread_cpu() - t0;
      double t_encode = 0, t_write = 0;
      std::vector<std::uint8_t> png;
      if (!path.empty()) {
        t0 = thread_cpu();
        png = encode_png_scanlines(f->rgb.data(), f->width, f->height, png_);
        t_encode = thread_cpu() - t0;
        t0 = thread_cpu();
        const TempFile t = create_temp_beside(path);  // exclusively, a name of this process
        tmp = t.path;
        try {
          write_all(t.fd, png.data(), png.size(), path);
        } catch (...) {
          ::close(t.fd);
          throw;
        }
        close_checked(t.fd, path);
        t_write = thread_cpu() - t0;
      }
      thread_local std::vector<std::uint8_t> packed;  // for ffmpeg: the scanlines without their filter bytes
      if (video_) {
        t0 = thread_cpu();
        const size_t row = static_cast<size_t>(f->width) * 3;
        packed.resize(row * f->height);
        for (int y = 0; y < f->height; ++y) std::memcpy(&packed[row * y], &f->rgb[f->stride() * y + 1], row);
        t_write += thread_cpu() - t0;
      }
      // put into place in frame order
      std::unique_lock<std::mutex> lock(mutex_);
      times_.finish += t_finish;
      times_.encode += t_encode;
      committed_cv_.wait(lock, [&] { return next_commit_ == f->index || failed_; });
      if (failed_) {
        if (!tmp.empty()) std::remove(tmp.c_str());
        return;
      }
      lock.unlock();  // this worker holds the turn until next_commit_ moves on
      t0 = thread_cpu();
      if (!path.empty()) {
        const std::string from = tmp;
        tmp.clear();
        publish(from, path);  // only over a regular file or nothing
      }
      if (video_) video_->write(packed.data(), packed.size());
      t_write += thread_cpu() - t0;
      lock.lock();
      times_.write += t_write;
      ++next_commit_;
      ++written_;
      bytes_ += static_cast<long>(png.size());
      committed_cv_.notify_all();
    } catch (const std::exception& e) {
      if (!tmp.empty()) std::remove(tmp.c_str());
      fail(e.what());
      return;
    }
  }
}

}  // namespace loopsim::render

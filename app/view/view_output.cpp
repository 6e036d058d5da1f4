// loopsim view: what it writes: screenshots, recordings and the script's
// state dumps of every window (viewer_base.hpp), a chain scene's saved scenes
// and dumps (viewer.hpp). Scenes, screenshots and dumps are written
// whole to a temporary file and renamed into place only over a regular file or
// nothing (sim/io/output_file.hpp); a failure leaves no file, names the path on
// stderr and makes a script's exit code 1.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <thread>

#include "app/view/viewer.hpp"
#include "render/output/image.hpp"
#include "render/output/postprocess.hpp"
#include "sim/io/output_file.hpp"
#include "sim/io/scene_writer.hpp"

namespace loopsim::view {
void Viewer::save_scene(const std::string& path) {
  const std::string p = path.empty() ? under(opt_.out_dir, running_.name + "_tuned_" + std::to_string(save_count_++) + ".json") : path;
  Scene s = tuned;
  s.render.camera.target = draw_->camera().target;
  s.render.camera.distance = draw_->camera().distance;
  s.render.camera.azimuth_deg = draw_->camera().azimuth_deg;
  s.render.camera.elevation_deg = draw_->camera().elevation_deg;
  try {
    write_file_atomic(p, scene_to_json(s).dump(2) + "\n", true);
    message_ = "saved " + p + (restart_pending() ? " (with the settings that wait for a restart)" : "");
  } catch (const std::exception& e) {
    message_ = std::string("save failed: ") + e.what();
    write_failed_ = true;
  }
  std::fprintf(stderr, "loopsim view: %s\n", message_.c_str());
}

void ViewerBase::screenshot(const std::string& path) {
  pending_shots_.push_back(path.empty() ? under(opt_.out_dir, scene_name() + "_screenshot_" + std::to_string(shot_count_++) + ".png") : path);
}

void ViewerBase::toggle_record(const std::string& dir) {
  if (writer_) {
    std::string what = "recorded " + std::to_string(record_frames_) + " frames into " + record_dir_;
    try {
      writer_->finish();
      if (video_) {
        video_->finish();
        what += " and " + record_dir_ + ".mp4";
      }
    } catch (const std::exception& e) {
      what = std::string("recording failed: ") + e.what();
      write_failed_ = true;
    }
    writer_.reset();
    video_.reset();
    message_ = what;
    std::fprintf(stderr, "loopsim view: %s\n", what.c_str());
    return;
  }
  record_dir_ = dir.empty() ? under(opt_.out_dir, scene_name() + "_record_" + std::to_string(record_count_++)) : dir;
  std::error_code ec;
  std::filesystem::create_directories(record_dir_, ec);
  if (!std::filesystem::is_directory(record_dir_)) {
    message_ = "cannot record: cannot create " + record_dir_;
    write_failed_ = true;
    std::fprintf(stderr, "loopsim view: %s\n", message_.c_str());
    return;
  }
  const std::string ffmpeg = render::find_ffmpeg();
  try {
    if (!ffmpeg.empty())
      video_ = std::make_unique<render::VideoPipe>(ffmpeg, record_dir_ + ".mp4", draw_->width(), draw_->height(),
                                                   opt_.fps_cap > 0 ? opt_.fps_cap : 60.0, record_dir_ + "/ffmpeg.log");
    const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    writer_ = std::make_unique<render::FrameWriter>(record_dir_, video_.get(), threads, 2 * threads + 2);
  } catch (const std::exception& e) {
    video_.reset();
    message_ = std::string("cannot record: ") + e.what();
    write_failed_ = true;
    std::fprintf(stderr, "loopsim view: %s\n", message_.c_str());
    return;
  }
  record_frames_ = 0;
  record_w_ = draw_->width();
  record_h_ = draw_->height();
  message_ = "recording into " + record_dir_ + (ffmpeg.empty() ? " (no ffmpeg on PATH: PNG only)" : "");
}

void ViewerBase::write_state(const std::string& path) { pending_dumps_.push_back(path); }

// After the frame's steps, like a screenshot: the state the frame shows.
void Viewer::dump_state(const std::string& path) {
  char buf[1024];
  const Eigen::Vector3d& x = snap_.bodies[0].x;
  std::snprintf(buf, sizeof buf,
                "{\"t\": %.17g, \"steps\": %ld, \"paused\": %s, \"energy\": %.17g, \"e0\": %.17g, \"work\": %.17g, "
                "\"platform\": [%.17g, %.17g, %.17g], \"wrench_force\": %.17g, \"speed\": %.17g, \"stopped\": %s, "
                "\"fps\": %.4g, \"rtf\": %.4g, \"ns_per_step\": %.4g, \"behind\": %s}\n",
                snap_.t, sim_->steps(), paused ? "true" : "false", snap_.energy, e0_, snap_.work, x.x(), x.y(), x.z(),
                perturbing_ ? (spring_k_ * (grab_target_ - (x + snap_.bodies[0].q * (anchor_body_ - running_.mechanism.platform.com)))).norm() : 0.0,
                speed, stopped() ? "true" : "false", stats_.fps, stats_.rtf, stats_.ns_per_step,
                stats_.behind ? "true" : "false");
  // the efforts held now, and the window rectangle the bodies' origins project to
  std::string text(buf);
  text.pop_back();  // "}\n"
  text.pop_back();
  text += ", \"tau\": [";
  for (size_t i = 0; i < snap_.tau_a.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%.17g", i ? ", " : "", snap_.tau_a[i]);
    text += buf;
  }
  text += "]";
  std::vector<Eigen::Vector3d> points;
  for (const BodyState& b : snap_.bodies) points.push_back(b.x);
  write_dump(std::move(text), points, path);
}

void ViewerBase::after_draw() {
  const int w = draw_->width(), h = draw_->height();
  for (const std::string& p : pending_dumps_) dump_state(p);
  pending_dumps_.clear();
  if (writer_ && (w != record_w_ || h != record_h_)) {  // a video has one frame size
    toggle_record("");
    message_ += " (stopped: the window changed size)";
  }
  if (pending_shots_.empty() && !writer_) return;
  std::vector<std::uint8_t> rgba(static_cast<size_t>(w) * h * 4);
  window_->read_back(rgba.data(), w, h);
  for (const std::string& p : pending_shots_) {
    render::Image im;
    im.width = w;
    im.height = h;
    im.rgb.resize(static_cast<size_t>(w) * h * 3);
    render::finish_frame(rgba.data(), w, h, false, {}, im.rgb.data());
    try {
      render::write_png(p, im);
      message_ = "screenshot " + p;
    } catch (const std::exception& e) {
      message_ = std::string("screenshot failed: ") + e.what();
      write_failed_ = true;
    }
    std::fprintf(stderr, "loopsim view: %s\n", message_.c_str());
  }
  pending_shots_.clear();
  if (writer_) {
    std::shared_ptr<render::Frame> f = pool_.acquire(w, h);
    f->index = record_frames_++;
    f->fxaa = false;
    std::memcpy(f->rgba.data(), rgba.data(), f->rgba.size());
    try {
      writer_->push(std::move(f));
    } catch (const std::exception& e) {
      message_ = std::string("recording failed: ") + e.what();
      write_failed_ = true;
      writer_.reset();
      video_.reset();
    }
  }
}

}  // namespace loopsim::view

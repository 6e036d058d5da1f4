// Strict reading of JSON scene and mechanism files: every error names the file
// and the field, and unknown fields are errors (finish()).
#pragma once

#include <cstddef>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace loopsim {

// Input files are regular files of bounded size: a FIFO, a device, a directory
// or an oversized file is refused before it is read (no hang, bounded memory).
constexpr std::size_t kMaxJsonBytes = std::size_t{16} << 20;  // scene and mechanism files
// Why `path` cannot be read as an input file of at most max_bytes ("" if it can).
std::string input_file_problem(const std::string& path, std::size_t max_bytes);
// The whole file after those checks; errors name the file.
std::string read_input_file(const std::string& path, std::size_t max_bytes);

class JsonObject {
 public:
  JsonObject(const nlohmann::json& j, std::string file, std::string path);
  static nlohmann::json parse_file(const std::string& file);
  // Parses text read from `file`: malformed JSON, numbers beyond a double and
  // duplicate keys are errors naming the file (and the field where known).
  static nlohmann::json parse_text(const std::string& text, const std::string& file);

  bool has(const std::string& key) const { return j_.contains(key); }
  const nlohmann::json& raw(const std::string& key);
  double number(const std::string& key);
  double number(const std::string& key, double fallback);
  double positive(const std::string& key);
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key);
  std::string string(const std::string& key, const std::string& fallback);
  // A name (of a body, joint, chain, scene): not empty, no control characters,
  // no ',' or '"' (names become CSV column names and file names).
  std::string name(const std::string& key);
  std::vector<double> numbers(const std::string& key, int size = -1);
  Eigen::Vector3d vec3(const std::string& key);
  JsonObject object(const std::string& key);
  std::vector<JsonObject> objects(const std::string& key);
  // Throws if the object holds a field that was never read.
  void finish() const;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  std::string where(const std::string& key) const;
  const std::string& file() const { return file_; }

 private:
  const nlohmann::json& j_;
  std::string file_, path_;
  std::set<std::string> used_;
  const nlohmann::json& get(const std::string& key);
};

// The file that field `key` names (a path relative to o's file's folder, or
// absolute), checked to be readable as an input file of at most max_bytes;
// fails naming the field.
std::string referenced_file(JsonObject& o, const std::string& key, std::size_t max_bytes = kMaxJsonBytes);

// A scene's "name": a name (JsonObject::name) without '/', since it names the output file.
std::string scene_name(JsonObject& o);

// A rotation given as "rpy" (roll, pitch, yaw in rad: R = Rz Ry Rx) or as "R"
// (9 numbers, row-major, checked to be a rotation).
Eigen::Matrix3d read_rotation(JsonObject& o);

}  // namespace loopsim

#include "sim/json_reader.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <Eigen/Geometry>

#include "sim/error.hpp"

namespace loopsim {

JsonObject::JsonObject(const nlohmann::json& j, std::string file, std::string path)
    : j_(j), file_(std::move(file)), path_(std::move(path)) {
  if (!j_.is_object()) throw InputError(file_ + ": " + (path_.empty() ? "top level" : path_) + ": expected an object");
}

nlohmann::json JsonObject::parse_file(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::parse_error& e) {
    std::string msg = e.what();
    const auto pos = msg.find("parse error");
    throw InputError(file + ": malformed JSON: " + (pos == std::string::npos ? msg : msg.substr(pos)));
  }
}

std::string JsonObject::where(const std::string& key) const {
  return file_ + ": field '" + (path_.empty() ? key : path_ + "." + key) + "'";
}

void JsonObject::fail(const std::string& key, const std::string& what) const {
  throw InputError(where(key) + ": " + what);
}

const nlohmann::json& JsonObject::get(const std::string& key) {
  if (!j_.contains(key)) fail(key, "missing");
  used_.insert(key);
  return j_.at(key);
}

const nlohmann::json& JsonObject::raw(const std::string& key) { return get(key); }

double JsonObject::number(const std::string& key) {
  const auto& v = get(key);
  if (!v.is_number()) fail(key, "expected a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(key, "not finite");
  return x;
}

double JsonObject::number(const std::string& key, double fallback) { return has(key) ? number(key) : fallback; }

double JsonObject::positive(const std::string& key) {
  const double x = number(key);
  if (!(x > 0.0)) fail(key, "must be positive");
  return x;
}

bool JsonObject::boolean(const std::string& key, bool fallback) {
  if (!has(key)) return fallback;
  const auto& v = get(key);
  if (!v.is_boolean()) fail(key, "expected true or false");
  return v.get<bool>();
}

std::string JsonObject::string(const std::string& key) {
  const auto& v = get(key);
  if (!v.is_string()) fail(key, "expected a string");
  return v.get<std::string>();
}

std::string JsonObject::string(const std::string& key, const std::string& fallback) {
  return has(key) ? string(key) : fallback;
}

std::vector<double> JsonObject::numbers(const std::string& key, int size) {
  const auto& v = get(key);
  if (!v.is_array()) fail(key, "expected an array of numbers");
  std::vector<double> out;
  for (const auto& x : v) {
    if (!x.is_number()) fail(key, "expected an array of numbers");
    out.push_back(x.get<double>());
    if (!std::isfinite(out.back())) fail(key, "not finite");
  }
  if (size >= 0 && static_cast<int>(out.size()) != size)
    fail(key, "expected " + std::to_string(size) + " numbers, got " + std::to_string(out.size()));
  return out;
}

Eigen::Vector3d JsonObject::vec3(const std::string& key) {
  const auto v = numbers(key, 3);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

JsonObject JsonObject::object(const std::string& key) {
  const auto& v = get(key);
  if (!v.is_object()) fail(key, "expected an object");
  return JsonObject(v, file_, path_.empty() ? key : path_ + "." + key);
}

std::vector<JsonObject> JsonObject::objects(const std::string& key) {
  const auto& v = get(key);
  if (!v.is_array()) fail(key, "expected an array of objects");
  std::vector<JsonObject> out;
  const std::string base = path_.empty() ? key : path_ + "." + key;
  for (size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_object()) fail(key + "[" + std::to_string(i) + "]", "expected an object");
    out.emplace_back(v[i], file_, base + "[" + std::to_string(i) + "]");
  }
  return out;
}

void JsonObject::finish() const {
  for (auto it = j_.begin(); it != j_.end(); ++it)
    if (!used_.count(it.key())) throw InputError(where(it.key()) + ": unknown field");
}

Eigen::Matrix3d read_rotation(JsonObject& o) {
  if (o.has("rpy") && o.has("R")) o.fail("R", "give either 'rpy' or 'R', not both");
  if (o.has("R")) {
    const auto v = o.numbers("R", 9);
    Eigen::Matrix3d R;
    R << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9 || R.determinant() < 0)
      o.fail("R", "not a rotation matrix (orthonormal, determinant +1)");
    return R;
  }
  if (o.has("rpy")) {
    const Eigen::Vector3d a = o.vec3("rpy");
    return (Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
  }
  return Eigen::Matrix3d::Identity();
}

}  // namespace loopsim

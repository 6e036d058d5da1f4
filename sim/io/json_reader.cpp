#include "sim/io/json_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include <Eigen/Geometry>

#include "sim/model/error.hpp"

namespace loopsim {

JsonObject::JsonObject(const nlohmann::json& j, std::string file, std::string path)
    : j_(j), file_(std::move(file)), path_(std::move(path)) {
  if (!j_.is_object()) throw InputError(file_ + ": " + (path_.empty() ? "top level" : path_) + ": expected an object");
}

namespace {

std::string mib(std::size_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }

std::string type_problem(mode_t mode) {
  if (S_ISDIR(mode)) return "is a directory, not a file";
  if (S_ISFIFO(mode)) return "is a FIFO (named pipe), not a regular file";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "is a device, not a regular file";
  if (S_ISSOCK(mode)) return "is a socket, not a regular file";
  if (!S_ISREG(mode)) return "is not a regular file";
  return "";
}

std::string errno_problem(int err) {
  if (err == ENOENT) return "file not found";
  if (err == ELOOP) return "too many levels of symbolic links";
  if (err == ENAMETOOLONG) return "file name too long";
  return std::string("cannot open: ") + std::strerror(err);
}

std::string size_problem(off_t size, std::size_t max_bytes) {
  if (static_cast<unsigned long long>(size) <= max_bytes) return "";
  return "larger than " + mib(max_bytes) + " (" + std::to_string(size) + " bytes)";
}

// Where the parser is (the field being read), for duplicate keys and number
// overflow; paths are written like JsonObject's ("a.b[2].c").
class FieldTracker {
 public:
  bool event(nlohmann::json::parse_event_t e, const nlohmann::json& parsed, const std::string& file) {
    using E = nlohmann::json::parse_event_t;
    switch (e) {
      case E::object_start:
      case E::array_start:
        start_element();
        if (frames_.size() >= kMaxDepth) throw InputError(file + ": field '" + path() + "': nested too deeply (over 64 levels)");
        frames_.push_back({e == E::object_start, {}, {}, false, 0});
        break;
      case E::key: {
        Frame& f = frames_.back();
        f.key = parsed.get<std::string>();
        f.has_key = true;
        if (!f.keys.insert(f.key).second) throw InputError(file + ": field '" + path() + "': duplicate key");
        break;
      }
      case E::object_end:
      case E::array_end: frames_.pop_back(); break;
      case E::value: start_element(); break;
    }
    return true;
  }
  // The field being parsed ("top level" outside any object).
  std::string path() const {
    std::string p;
    for (const Frame& f : frames_) {
      if (f.object && f.has_key) p += (p.empty() ? "" : ".") + f.key;
      if (!f.object && f.count > 0) p += "[" + std::to_string(f.count - 1) + "]";
    }
    return p.empty() ? "top level" : p;
  }
  // A value failed to parse: it is the element after the last one begun.
  void failed_element() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().count;
  }

 private:
  struct Frame {
    bool object;
    std::set<std::string> keys;
    std::string key;
    bool has_key;
    long count;  // arrays: elements begun
  };
  static constexpr size_t kMaxDepth = 64;
  std::vector<Frame> frames_;
  void start_element() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().count;
  }
};

// The NaN or Infinity literal (any case, one sign, "inf" too) around byte
// `byte` (1-based, where the parser stopped) of `text`; "" if it is none.
std::string word_at(const std::string& text, std::size_t byte) {
  auto part = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '+' || c == '-'; };
  std::size_t a = std::min(byte > 0 ? byte - 1 : 0, text.size()), b = a;
  while (a > 0 && part(text[a - 1])) --a;
  while (b < text.size() && part(text[b])) ++b;
  const std::string word = text.substr(a, b - a);
  std::string bare;
  for (std::size_t i = !word.empty() && (word[0] == '+' || word[0] == '-'); i < word.size(); ++i)
    bare += static_cast<char>(std::tolower(static_cast<unsigned char>(word[i])));
  return bare == "nan" || bare == "inf" || bare == "infinity" ? word : "";
}

// "line L, column C" of a parser message ("" if it has none).
std::string line_column(const std::string& msg) {
  const auto at = msg.find("at line ");
  if (at == std::string::npos) return "";
  return msg.substr(at + 3, msg.find(':', at) - at - 3);
}

}  // namespace

std::string input_file_problem(const std::string& path, std::size_t max_bytes) {
  if (path.empty()) return "empty file name";
  if (path.find('\0') != std::string::npos) return "file name contains a NUL character";
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return errno_problem(errno);
  if (std::string why = type_problem(st.st_mode); !why.empty()) return why;
  return size_problem(st.st_size, max_bytes);
}

std::string read_input_file(const std::string& path, std::size_t max_bytes) {
  if (std::string why = input_file_problem(path, max_bytes); !why.empty()) throw InputError(path + ": " + why);
  // O_NONBLOCK: a file replaced by a FIFO after the check must not block open()
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) throw InputError(path + ": " + errno_problem(errno));
  struct stat st;
  std::string why = ::fstat(fd, &st) != 0 ? errno_problem(errno) : type_problem(st.st_mode);
  std::string text;
  if (why.empty()) why = size_problem(st.st_size, max_bytes);
  if (why.empty()) {
    text.resize(static_cast<std::size_t>(st.st_size) + 1);
    std::size_t got = 0;
    while (got < text.size()) {
      const ssize_t n = ::read(fd, &text[got], text.size() - got);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) { why = std::string("read error: ") + std::strerror(errno); break; }
      if (n == 0) break;
      got += static_cast<std::size_t>(n);
    }
    if (why.empty() && got > static_cast<std::size_t>(st.st_size)) why = "changed while being read";
    text.resize(got);
  }
  ::close(fd);
  if (!why.empty()) throw InputError(path + ": " + why);
  return text;
}

nlohmann::json JsonObject::parse_file(const std::string& file) {
  return parse_text(read_input_file(file, kMaxJsonBytes), file);
}

nlohmann::json JsonObject::parse_text(const std::string& text, const std::string& file) {
  FieldTracker where;
  try {
    return nlohmann::json::parse(text, [&](int, nlohmann::json::parse_event_t e, nlohmann::json& parsed) {
      return where.event(e, parsed, file);
    });
  } catch (const nlohmann::json::parse_error& e) {
    std::string msg = e.what();
    const auto pos = msg.find("parse error");
    if (msg.find("while parsing value") != std::string::npos) {
      where.failed_element();
      const std::string word = word_at(text, e.byte);
      if (!word.empty()) throw InputError(file + ": field '" + where.path() + "': not a finite number: '" + word +
                                          "' (NaN and Infinity are not JSON; " + line_column(msg) + ")");
      throw InputError(file + ": field '" + where.path() + "': malformed JSON: " +
                       (pos == std::string::npos ? msg : msg.substr(pos)));
    }
    throw InputError(file + ": malformed JSON: " + (pos == std::string::npos ? msg : msg.substr(pos)));
  } catch (const nlohmann::json::exception& e) {
    // 406: a number beyond the range of a double (1e400, a 400-digit integer)
    where.failed_element();
    std::string msg = e.what();
    const auto pos = msg.find("] ");
    throw InputError(file + ": field '" + where.path() + "': " +
                     (pos == std::string::npos ? msg : msg.substr(pos + 2)) + " (beyond the range of a double)");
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
  if (std::fpclassify(x) == FP_SUBNORMAL) fail(key, "too small (subnormal)");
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

std::string JsonObject::name(const std::string& key) {
  const std::string s = string(key);
  if (s.empty()) fail(key, "must not be empty");
  if (s.size() > 200) fail(key, "longer than 200 characters");
  for (const char c : s)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f || c == ',' || c == '"')
      fail(key, "must not contain control characters, ',' or '\"'");
  return s;
}

std::vector<double> JsonObject::numbers(const std::string& key, int size) {
  const auto& v = get(key);
  if (!v.is_array()) fail(key, "expected an array of numbers");
  std::vector<double> out;
  for (const auto& x : v) {
    if (!x.is_number()) fail(key, "expected an array of numbers");
    out.push_back(x.get<double>());
    if (!std::isfinite(out.back())) fail(key, "not finite");
    if (std::fpclassify(out.back()) == FP_SUBNORMAL) fail(key, "too small (subnormal)");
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

std::string referenced_file(JsonObject& o, const std::string& key, std::size_t max_bytes) {
  std::filesystem::path p = o.string(key);
  if (p.is_relative()) p = std::filesystem::path(o.file()).parent_path() / p;
  if (const std::string why = input_file_problem(p.string(), max_bytes); !why.empty()) o.fail(key, p.string() + ": " + why);
  return p.lexically_normal().string();
}

std::string scene_name(JsonObject& o) {
  std::string name = o.name("name");
  if (name.find('/') != std::string::npos) o.fail("name", "must not contain '/' (it names the output file)");
  return name;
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

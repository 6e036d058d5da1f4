// libFuzzer target for the input readers: the scene and mechanism loaders,
// the torque-history reader and the flag parser. The first byte picks the
// reader, the rest is the input (written to a file: the loaders read files).
// InputError is the expected way to refuse; anything else (a crash, another
// exception, a sanitizer report, a hang past -timeout) is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "sim/actuator.hpp"
#include "sim/error.hpp"
#include "sim/mechanism_io.hpp"
#include "sim/scene.hpp"

namespace fs = std::filesystem;
using namespace loopsim;

namespace {

fs::path g_dir;     // scratch: mechanisms/ (copies of the assets), scenes/
Scene g_scene;      // a loaded reference scene, for the flags

void write(const fs::path& p, const uint8_t* data, size_t size) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

void flags(const uint8_t* data, size_t size) {
  std::vector<std::string> words{"loopsim", "simulate"};
  std::string w;
  for (size_t i = 0; i < size; ++i) {
    if (data[i] == '\n') words.push_back(std::move(w)), w.clear();
    else w.push_back(static_cast<char>(data[i]));
  }
  if (!w.empty()) words.push_back(w);
  std::vector<char*> argv;
  for (std::string& s : words) argv.push_back(s.data());
  cli::Args a(static_cast<int>(argv.size()), argv.data(), 2);
  std::string v;
  int width = 0, height = 0;
  CameraSettings camera;
  if (a.value("--size", v)) cli::parse_size(v, width, height);
  if (a.value("--camera", v)) cli::parse_camera(v, camera);
  if (a.value("--every", v)) cli::parse_long("--every", v);
  if (a.value("--fps", v)) cli::parse_double("--fps", v);
  const cli::SolverFlags sf = cli::read_solver_flags(a);
  const cli::OdeCliFlags of = cli::read_ode_flags(a);
  a.positional();
  Scene s = g_scene;
  cli::apply_solver_flags(sf, s);
  cli::apply_ode_flags(of, s);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_dir = fs::temp_directory_path() / ("loopsim_fuzz_" + std::to_string(getpid()));
  fs::remove_all(g_dir);
  fs::create_directories(g_dir / "scenes");
  fs::copy(std::string(LOOPSIM_ASSETS) + "/mechanisms", g_dir / "mechanisms");
  fs::copy(std::string(LOOPSIM_FUZZ_SEEDS) + "/torques.csv", g_dir / "scenes" / "torques.csv");
  g_scene = load_scene(std::string(LOOPSIM_ASSETS) + "/scenes/shoulder-track.json");
  std::atexit([] { fs::remove_all(g_dir); });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int which = data[0] % 4;
  ++data, --size;
  try {
    if (which == 0) {
      const fs::path p = g_dir / "scenes" / "fuzz.json";
      write(p, data, size);
      load_scene(p.string());
    } else if (which == 1) {
      const fs::path p = g_dir / "mechanisms" / "fuzz.json";
      write(p, data, size);
      load_mechanism(p.string());
    } else if (which == 2) {
      const fs::path p = g_dir / "scenes" / "fuzz.csv";
      write(p, data, size);
      ActuatorLaw law;
      load_torque_csv(law, p.string(), 3);
    } else {
      flags(data, size);
    }
  } catch (const InputError&) {
  }
  return 0;
}

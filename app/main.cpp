// loopsim: closed-chain robot simulation with minimal-coordinate dynamics
// (Kang & Freeman, loop constraints by PCDM, HOCM and ICTM).
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "sim/error.hpp"

namespace {

const char* kUsage =
    "usage: loopsim <command> [options]\n"
    "\n"
    "commands:\n"
    "  simulate SCENE   integrate a scene and write its trajectory CSV\n"
    "  inspect SCENE    print the mechanism summary and its conditioning\n"
    "  render SCENE     simulate a scene and draw its frames (PNG, MP4) off-screen\n"
    "  bench            speed against error of every method, integrator and step; op counts\n"
    "\n"
    "  loopsim <command> --help   options of a command\n"
    "  loopsim --version          version\n";

// Every message is one readable line: control characters in names and values
// are escaped (\n, \r, \t, \xNN) and very long messages are shortened.
std::string one_line(const std::string& msg) {
  constexpr size_t kMax = 2000;
  std::string out;
  size_t n = 0;
  for (; n < msg.size() && out.size() < kMax; ++n) {
    const unsigned char c = static_cast<unsigned char>(msg[n]);
    if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if (c == '\t') out += "\\t";
    else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  while (n < msg.size() && (static_cast<unsigned char>(msg[n]) & 0xc0) == 0x80) out += msg[n++];  // whole UTF-8 character
  if (n < msg.size()) out += "... (" + std::to_string(msg.size() - n) + " more characters)";
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::printf("loopsim %s\n", loopsim::cli::kVersion);
    return 0;
  }
  const std::string cmd = argv[1];
  try {
    if (cmd == "simulate") return loopsim::cmd_simulate(argc, argv);
    if (cmd == "inspect") return loopsim::cmd_inspect(argc, argv);
    if (cmd == "render") return loopsim::cmd_render(argc, argv);
    if (cmd == "bench") return loopsim::cmd_bench(argc, argv);
    std::fprintf(stderr, "loopsim: unknown command '%s' (see loopsim --help)\n", one_line(cmd).c_str());
    return 2;
  } catch (const loopsim::InputError& e) {
    std::fprintf(stderr, "loopsim: error: %s\n", one_line(e.what()).c_str());
    return 2;
  } catch (const loopsim::SimulationError& e) {
    std::fprintf(stderr, "loopsim: simulation stopped: %s\n", one_line(e.what()).c_str());
    return 3;
  } catch (const loopsim::WriteError& e) {
    std::fprintf(stderr, "loopsim: error: %s\n", one_line(e.what()).c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "loopsim: internal error: %s\n", one_line(e.what()).c_str());
    return 1;
  }
}

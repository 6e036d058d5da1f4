// loopsim: closed-chain robot simulation with minimal-coordinate dynamics
// (Kang & Freeman, loop constraints by PCDM, HOCM and ICTM).
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "sim/model/error.hpp"

namespace {

using loopsim::cli::one_line;

std::string usage() {
  std::string out = "usage: loopsim <command> [options]\n\ncommands:\n";
  for (const loopsim::Command& c : loopsim::kCommands) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-16s %s\n", (std::string(c.name) + " " + c.args).c_str(), c.summary);
    out += line;
  }
  return out + "\n  loopsim <command> --help   options of a command\n  loopsim --version          version\n";
}

// Closed standard descriptors are reopened on /dev/null (stdout read-only, so
// that writing to it fails) lest an output file be opened as one of them.
// A file-size limit and a closed pipe fail the write (EFBIG, EPIPE) that the
// command reports, instead of killing the process by SIGXFSZ or SIGPIPE.
void prepare_process() {
  for (int fd = 0; fd <= 2; ++fd)
    if (::fcntl(fd, F_GETFD) < 0 && errno == EBADF) {
      const int n = ::open("/dev/null", fd == 2 ? O_WRONLY : O_RDONLY);
      if (n >= 0 && n != fd) {
        ::dup2(n, fd);
        ::close(n);
      }
    }
  std::signal(SIGXFSZ, SIG_IGN);
  std::signal(SIGPIPE, SIG_IGN);
}

// What the command printed must have reached stdout (a full disk, a closed
// pipe): otherwise exit 1 with a line on stderr.
int check_stdout(int code) {
  errno = 0;
  if (std::fflush(stdout) == 0 && !std::ferror(stdout)) return code;
  const int err = errno;
  std::fprintf(stderr, "loopsim: error: stdout: write failed: %s\n", err ? std::strerror(err) : "unknown error");
  return code == 0 ? 1 : code;
}

int run(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    std::fputs(usage().c_str(), argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::printf("loopsim %s\n", loopsim::cli::kVersion);
    return 0;
  }
  const std::string cmd = argv[1];
  try {
    for (const loopsim::Command& c : loopsim::kCommands)
      if (cmd == c.name) return c.run(argc, argv);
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

}  // namespace

int main(int argc, char** argv) {
  prepare_process();
  const int code = run(argc, argv);
  return check_stdout(code);
}

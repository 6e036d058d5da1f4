// loopsim view SCENE [options]: runs loopsim-view (app/view/), the interactive
// window, which is a second executable because it draws through libGL where
// loopsim draws through OSMesa (CMakeLists.txt says why one process cannot
// link both). Everything after "view" is passed on unchanged.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "sim/model/error.hpp"

namespace loopsim {

int cmd_view(int argc, char** argv) {
  std::string self(4096, '\0');
  const ssize_t n = ::readlink("/proc/self/exe", self.data(), self.size() - 1);
  if (n <= 0) throw InputError(std::string("view: cannot find the loopsim executable: ") + std::strerror(errno));
  self.resize(static_cast<size_t>(n));
  const std::string viewer = self.substr(0, self.rfind('/') + 1) + "loopsim-view";
  std::vector<char*> args;
  args.push_back(const_cast<char*>(viewer.c_str()));
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  ::execv(viewer.c_str(), args.data());
  throw InputError("view: cannot run '" + viewer + "' (" + std::strerror(errno) +
                   "): build the loopsim-view target, or use loopsim render");
}

}  // namespace loopsim

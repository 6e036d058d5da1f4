// loopsim-view: the interactive window of `loopsim view SCENE` (viewer.hpp).
// A second executable because it draws through libGL where loopsim draws
// through OSMesa (CMakeLists.txt says why one process cannot link both).
#include <cstdio>
#include <cstring>
#include <string>

#include "app/cli.hpp"
#include "app/view/graph_viewer.hpp"
#include "app/view/view_options.hpp"
#include "app/view/viewer.hpp"
#include "sim/io/graph_scene.hpp"
#include "sim/model/error.hpp"

namespace {

const std::string kHelp =
    "usage: loopsim view SCENE [options]\n"
    "\n"
    "Opens a window that runs SCENE in real time (needs a display; without one use\n"
    "loopsim render). The scene, the joint key and the plots are drawn by the code of\n"
    "loopsim render; a panel tunes the controller live and the solver with a restart.\n"
    "\n"
    "options:\n"
    "  --method " + loopsim::name_list(loopsim::kMethods, "|") + "   --integrator " +
    loopsim::name_list(loopsim::kIntegrators, "|") + "\n"
    "  --dt SECONDS   --tol X\n"
    "  --projection on|off   --independent adaptive|actuated   --on-defect " +
    loopsim::name_list(loopsim::kPolicies, "|") + "\n"
    "  --size WxH                window size (default 1280x720)\n"
    "  --camera AZ,EL,DIST[,TX,TY,TZ]  start camera (default: the scene's render camera)\n"
    "  --paused                  start paused\n"
    "  --speed X                 simulated seconds per wall second, 1/16 .. 16 (default 1)\n"
    "  --aa none|msaa4           anti-aliasing (default none: msaa4 costs ~2.5x per frame here)\n"
    "  --fps-cap N               frames per second at most, 1..1000 (default 60; 0: no cap)\n"
    "  --out DIR                 screenshots, saved scenes, recordings (default .)\n"
    "  --csv FILE                one trajectory row per step, the simulate format\n"
    "  --no-panel                start with the panel hidden (tab shows it)\n"
    "  --script FILE.json        replay timed UI actions (README, \"Interactive viewer\")\n"
    "\n"
    "A scene whose mechanism is in the graph format runs on the general path (rk4\n"
    "or rk45, the scene's law), drawn as loopsim render draws it; its panel tunes a\n"
    "pd law's gains and reference or a constant law's efforts live. --method,\n"
    "--projection, --on-defect, --csv and the ODE flags are refused.\n"
    "\n"
    "keys: space pause/resume, right one control period (paused), backspace reset,\n"
    "[ ] slower/faster, r reset view, f follow the platform, tab panel, p screenshot,\n"
    "v record, ctrl+s save scene, ctrl+q quit. Mouse: left drag orbit, right or middle\n"
    "drag pan, wheel zoom, ctrl + left drag on the platform pulls it with a spring.\n"
    "Exit codes: 0 closed, 1 an output a --script asked for could not be written,\n"
    "2 bad input or no display, 130 interrupted.\n"
    "\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace loopsim;
  try {
    cli::Args args(argc, argv, 1);
    if (args.help()) {
      std::fputs(kHelp.c_str(), stdout);
      std::fputs(cli::kOdeHelp, stdout);
      return 0;
    }
    const view::ViewOptions o = view::read_view_options(args);
    if (is_graph_scene(o.scene_file)) {
      view::GraphViewer viewer(o);
      return viewer.run();
    }
    view::Viewer viewer(o);
    return viewer.run();
  } catch (const render::NoDisplay& e) {
    std::fprintf(stderr, "loopsim view: %s; for frames without a display use loopsim render SCENE --out DIR\n", e.what());
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "loopsim: error: %s\n", cli::one_line(e.what()).c_str());
    return 2;
  } catch (const SimulationError& e) {
    std::fprintf(stderr, "loopsim: simulation stopped: %s\n", cli::one_line(e.what()).c_str());
    return 3;
  } catch (const WriteError& e) {
    std::fprintf(stderr, "loopsim: error: %s\n", cli::one_line(e.what()).c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "loopsim: internal error: %s\n", cli::one_line(e.what()).c_str());
    return 1;
  }
}

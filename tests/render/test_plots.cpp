// The overlay plots' data: the y axis follows the time window (a start-up
// transient neither squashes the rest while it is in the window nor counts
// once it has scrolled out; hysteresis keeps the axis still), and render
// feeds the plots and the ODE comparison from every integration step, so its
// largest deviation is simulate's, not the frames' sample of it.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "fixtures.hpp"
#include "render/gl/overlay.hpp"
#include "render/gl/plot_history.hpp"
#include "run_loopsim.hpp"

namespace loopsim::test {
namespace {

using render::AxisState;
using render::Plot;

// A 25 N sine from t = 0 to t_end at 1 kHz, with a 1000 N spike in its first 20 ms.
Plot effort_plot(double t_end, double window) {
  Plot p;
  p.settings.window = window;
  p.series.push_back({"leg0", {}});
  for (int i = 0; i * 1e-3 <= t_end + 1e-12; ++i) {
    const double t = i * 1e-3;
    p.t.push_back(t);
    p.series[0].y.push_back(static_cast<float>(t < 0.02 ? 1000.0 : 25.0 * std::sin(2 * M_PI * t)));
  }
  return p;
}

size_t first_in_window(const Plot& p) {
  const double t1 = std::max(p.t.back(), p.settings.window), t0 = t1 - p.settings.window;
  return static_cast<size_t>(std::lower_bound(p.t.begin(), p.t.end(), t0) - p.t.begin());
}

TEST(PlotAxis, AStartUpSpikeInTheWindowIsClippedNotSquashingTheRest) {
  const Plot p = effort_plot(1.5, 3.0);  // window [0, 3] s: the spike is inside it
  AxisState axis;
  const render::LinearRange r = render::linear_range(p, first_in_window(p), axis);
  EXPECT_TRUE(r.clipped);
  EXPECT_LT(r.hi, 100.0) << "the axis would span the 1000 N spike";
  EXPECT_GE(r.hi, 25.0 - 1e-3);
  EXPECT_LE(r.lo, -25.0 + 1e-3);
}

TEST(PlotAxis, ATransientThatScrolledOutDoesNotCount) {
  const Plot p = effort_plot(5.0, 3.0);  // window [2, 5] s
  AxisState axis;
  const render::LinearRange r = render::linear_range(p, first_in_window(p), axis);
  EXPECT_FALSE(r.clipped);
  EXPECT_NEAR(r.hi, 25.0, 0.1);
  EXPECT_NEAR(r.lo, -25.0, 0.1);
}

TEST(PlotAxis, HysteresisKeepsTheAxisUntilTheDataShrinksBelow40Percent) {
  Plot p = effort_plot(5.0, 3.0);
  AxisState axis;
  render::linear_range(p, first_in_window(p), axis);
  const double lo = axis.lo, hi = axis.hi;
  for (float& y : p.series[0].y) y *= 0.8f;  // a little smaller: the axis stays
  render::LinearRange r = render::linear_range(p, first_in_window(p), axis);
  EXPECT_EQ(r.lo, lo);
  EXPECT_EQ(r.hi, hi);
  for (float& y : p.series[0].y) y *= 0.3f;  // much smaller: it follows
  r = render::linear_range(p, first_in_window(p), axis);
  EXPECT_LT(r.hi, 0.5 * hi);
  for (float& y : p.series[0].y) y *= 10.0f;  // larger: it grows at once
  r = render::linear_range(p, first_in_window(p), axis);
  EXPECT_GE(r.hi, 25.0 * 0.8 * 0.3 * 10 - 1e-3);
}

// Units follow each actuated joint: one slider among revolutes (the
// description only; nothing is simulated) names N / mm and N m / deg per series.
// Six legend rows in a 640x360 frame's plot (its height 46 px, rows of 12 px)
// stay inside the panel; rows that fit the plot centre on it.
TEST(PlotLegend, RowsThatDoNotFitThePlotStayInsideThePanel) {
  const float plot_top = 30, plot_bottom = 76, panel_top = 18, panel_bottom = 90;
  const render::LegendRows six = render::legend_rows(6, 12, plot_top, plot_bottom, panel_top, panel_bottom);
  EXPECT_GE(six.top, panel_top);
  EXPECT_LE(six.top + 6 * six.row, panel_bottom);
  EXPECT_GT(six.row, 11.0f) << "72 px hold six rows of 12 px: no squeeze needed";
  const render::LegendRows nine = render::legend_rows(9, 12, plot_top, plot_bottom, panel_top, panel_bottom);
  EXPECT_GE(nine.top, panel_top);
  EXPECT_LE(nine.top + 9 * nine.row, panel_bottom + 1e-4f);
  const render::LegendRows two = render::legend_rows(2, 12, plot_top, plot_bottom, panel_top, panel_bottom);
  EXPECT_FLOAT_EQ(two.top, 0.5f * (plot_top + plot_bottom) - 12);
  EXPECT_FLOAT_EQ(two.row, 12);
}

TEST(PlotUnits, AMixedMechanismNamesTheUnitOfEachSeries) {
  Scene s = test::scene("shoulder-track");
  const std::vector<PlotSettings> settings = {{PlotQuantity::Effort, PlotCorner::TopRight, 5.0},
                                              {PlotQuantity::TrackingError, PlotCorner::TopRight, 5.0}};
  {
    const render::PlotHistory same(s, settings);
    EXPECT_EQ(same.plots()[0].unit, "N m");
    EXPECT_EQ(same.plots()[1].unit, "deg");
    EXPECT_EQ(same.plots()[0].series[1].label, s.mechanism.chains[1].name);
  }
  ChainDesc& c = s.mechanism.chains[1];
  c.joints[c.actuated_index()].type = JointType::Prismatic;
  const render::PlotHistory mixed(s, settings);
  EXPECT_EQ(mixed.plots()[0].unit, "N, N m");
  EXPECT_EQ(mixed.plots()[0].series[0].label, s.mechanism.chains[0].name + " [N m]");
  EXPECT_EQ(mixed.plots()[0].series[1].label, c.name + " [N]");
  EXPECT_EQ(mixed.plots()[1].series[1].label, c.name + " [mm]");
  EXPECT_EQ(mixed.plots()[1].series[2].label, s.mechanism.chains[2].name + " [deg]");
}

double largest_deviation(const std::string& out) {
  static const std::regex re(R"(largest ([0-9.e+-]+) m)");
  std::smatch m;
  EXPECT_TRUE(std::regex_search(out, m, re)) << out;
  return m.empty() ? -1 : std::stod(m[1].str());
}

TEST(PlotFeed, RenderSeesTheLargestDeviationOfEveryStepAsSimulateDoes) {
  ScratchDir d("plots_feed");
  const std::string scene = std::string(LOOPSIM_ASSETS) + "/scenes/stewart-track.json";
  const RunResult s = run_loopsim({"simulate", scene, "--compare-ode", "--duration", "0.5", "--out",
                                   (d.path() / "sim.csv").string()},
                                  d.path());
  ASSERT_EQ(s.code, 0) << s.err;
  const RunResult r = run_loopsim({"render", scene, "--compare-ode", "--duration", "0.5", "--fps", "10", "--size",
                                   "320x240", "--no-png", "--out", (d.path() / "frames").string()},
                                  d.path());
  ASSERT_EQ(r.code, 0) << r.err;
  const double sim = largest_deviation(s.out), ren = largest_deviation(r.out);
  EXPECT_GT(sim, 0);
  EXPECT_NEAR(ren, sim, 1e-2 * sim) << "render at 10 fps would see only 6 of the 501 instants";
  if (!HasFailure()) d.remove();
}

}  // namespace
}  // namespace loopsim::test

// One step of the simulation loop allocates nothing on the heap: counted
// through a replaced global operator new.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "fixtures.hpp"
#include "sim/step/simulation.hpp"

#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace loopsim {
namespace {

void check_no_allocation(const std::string& name) {
  for (Method method : {Method::Hocm, Method::Ictm, Method::Pcdm}) {
    for (Integrator integ : {Integrator::Euler, Integrator::SymplecticEuler, Integrator::Heun, Integrator::Bs3, Integrator::Rk4}) {
      Scene s = test::scene(name);
      s.solver.method = method;
      s.solver.integrator = integ;
      s.solver.on_defect = Policy::Ignore;  // explicit Euler at 1 ms does not hold stewart-track's energy
      auto sim = make_simulation(s);
      sim->step();  // warm-up outside the count
      const long before = g_allocations.load();
      for (int i = 0; i < 200; ++i) sim->step();
      EXPECT_EQ(g_allocations.load() - before, 0) << name << " " << method_name(method) << " " << integrator_name(integ);
    }
  }
}

TEST(Allocation, CounterSeesAllocations) {
  const long before = g_allocations.load();
  std::vector<int>* v = new std::vector<int>(10);
  delete v;
  EXPECT_GE(g_allocations.load() - before, 2);
}

TEST(Allocation, PlanarShoulderStepAllocatesNothing) { check_no_allocation("shoulder-track"); }
TEST(Allocation, StewartPlatformStepAllocatesNothing) { check_no_allocation("stewart-track"); }
TEST(Allocation, CoastThroughSingularitiesAllocatesNothing) {
  Scene s = test::scene("shoulder-coast");
  auto sim = make_simulation(s);
  sim->step();
  const long before = g_allocations.load();
  for (int i = 0; i < 5000 - 1; ++i) sim->step();  // includes partition switches
  EXPECT_GT(sim->partition_switches(), 0);
  EXPECT_EQ(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace loopsim

// LOOPSIM_SIMD: the shipped binary with and without the chain pack gives the
// same trajectory to rounding, `simd=` says which ran, and a bad value is
// refused naming the variable.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "fixtures.hpp"

namespace loopsim {
namespace {

using test::shell;

std::vector<std::vector<double>> read_platform(const std::string& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<int> cols;
  std::stringstream hs(line);
  std::string name;
  for (int c = 0; std::getline(hs, name, ','); ++c)
    if (name == "platform.x" || name == "platform.y" || name == "platform.z") cols.push_back(c);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::vector<double> all;
    for (std::string v; std::getline(ls, v, ',');) all.push_back(std::stod(v));
    std::vector<double> row;
    for (int c : cols) row.push_back(all.at(c));
    rows.push_back(row);
  }
  return rows;
}

// The shipped binary with and without the pack: the same trajectory to
// rounding, `simd=` says which ran, and a bad LOOPSIM_SIMD is refused.
TEST(SimdEnvironment, SimulateWithAndWithoutThePackAgree) {
  const std::string scene = test::scene_path(test::stewart), dir = ::testing::TempDir();
  const std::string bin = LOOPSIM_BIN;
  const test::ShellResult off = shell("LOOPSIM_SIMD=off " + bin + " simulate " + scene + " --duration 1 --out " + dir + "off.csv");
  ASSERT_EQ(off.code, 0) << off.out;
  EXPECT_NE(off.out.find("simd=off"), std::string::npos) << off.out;
  const test::ShellResult on = shell(bin + " simulate " + scene + " --duration 1 --out " + dir + "on.csv");
  ASSERT_EQ(on.code, 0) << on.out;
  const PackKernels<6>* k = pack_kernels<6>(widest_pack_isa());
  EXPECT_NE(on.out.find(std::string("simd=") + (k ? pack_isa_name(k->isa) : "off")), std::string::npos) << on.out;
  const auto a = read_platform(dir + "off.csv"), b = read_platform(dir + "on.csv");
  ASSERT_EQ(a.size(), 1001u);
  ASSERT_EQ(a.size(), b.size());
  double worst = 0.0;
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t c = 0; c < 3; ++c) worst = std::max(worst, std::abs(a[i][c] - b[i][c]));
  EXPECT_LT(worst, 1e-12);
  std::printf("stewart-track 1 s: platform position with and without the pack within %.2e m\n", worst);
  // each value names what runs: avx2 and avx512 where the CPU has them (the
  // widest it has at most), off always
  const bool has_avx2 = pack_kernels<6>(PackIsa::Avx2) != nullptr, has_avx512 = pack_kernels<6>(PackIsa::Avx512) &&
                                                                                pack_kernels<6>(PackIsa::Avx512)->isa == PackIsa::Avx512;
  const std::string expect_avx2 = has_avx2 ? "avx2" : "off";
  const std::string expect_avx512 = has_avx512 ? "avx512" : expect_avx2;
  for (const auto& [want, expect] : {std::pair<std::string, std::string>{"avx2", expect_avx2}, {"avx512", expect_avx512}}) {
    const test::ShellResult r = shell("LOOPSIM_SIMD=" + want + " " + bin + " simulate " + scene + " --duration 0.05 --out " +
                                      dir + want + ".csv");
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("simd=" + expect + ":"), std::string::npos) << want << ": " << r.out;
  }
  const test::ShellResult bad = shell("LOOPSIM_SIMD=sse9 " + bin + " simulate " + scene + " --duration 0.01 --out " + dir + "bad.csv");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("LOOPSIM_SIMD"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("sse9"), std::string::npos) << bad.out;
}

}  // namespace
}  // namespace loopsim

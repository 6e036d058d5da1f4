// The name tables of the solver's choices (sim/model/solver.hpp): every
// value has exactly one name, every name reads back as its value, and the
// names are unique, so the reader, the writer and every --help agree.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "sim/model/solver.hpp"

namespace loopsim {
namespace {

template <class E, std::size_t K>
void check_table(const NamedValue<E> (&table)[K], int n_values) {
  EXPECT_EQ(static_cast<int>(K), n_values) << "a value without a row, or a row too many";
  std::set<std::string> names;
  std::set<int> values;
  for (const NamedValue<E>& row : table) {
    SCOPED_TRACE(row.name);
    E back{};
    ASSERT_TRUE(parse_name(table, row.name, back));
    EXPECT_EQ(back, row.value);
    EXPECT_STREQ(name_of(table, row.value), row.name);
    EXPECT_TRUE(names.insert(row.name).second) << "name used twice";
    EXPECT_TRUE(values.insert(static_cast<int>(row.value)).second) << "value named twice";
    EXPECT_GT(std::string(row.summary).size(), 5u);
  }
  for (int v = 0; v < n_values; ++v) EXPECT_NE(std::string(name_of(table, static_cast<E>(v))), "?") << v;
  E unused{};
  EXPECT_FALSE(parse_name(table, "no-such-name", unused));
}

TEST(SolverNames, EveryMethodIntegratorAndPolicyHasOneName) {
  check_table(kMethods, 3);
  check_table(kIntegrators, 6);
  check_table(kPolicies, 3);
  // the integrators the way users write them
  Integrator i{};
  ASSERT_TRUE(parse_integrator("heun", i));
  EXPECT_EQ(i, Integrator::Heun);
  EXPECT_EQ(integrator_order(i), 2);
  ASSERT_TRUE(parse_integrator("bs3", i));
  EXPECT_EQ(integrator_order(i), 3);
  ASSERT_TRUE(parse_integrator("symplectic-euler", i));
  EXPECT_EQ(i, Integrator::SymplecticEuler);
  Method m{};
  ASSERT_TRUE(parse_method("pcdm", m));
  EXPECT_EQ(m, Method::Pcdm);
}

}  // namespace
}  // namespace loopsim

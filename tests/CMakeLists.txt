find_package(GTest REQUIRED)
include(GoogleTest)

set(LOOPSIM_ASSETS ${PROJECT_SOURCE_DIR}/assets)

# One test executable per file: loopsim_test(test_foo) builds tests/test_foo.cpp.
function(loopsim_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE loopsim_app GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE LOOPSIM_ASSETS="${LOOPSIM_ASSETS}"
                                             LOOPSIM_BIN="$<TARGET_FILE:loopsim>")
  add_dependencies(${name} loopsim)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

loopsim_test(test_assets)
loopsim_test(test_chain_kinematics)
loopsim_test(test_loop_constraints)
loopsim_test(test_closed_chain_dynamics)
loopsim_test(test_simulation)
loopsim_test(test_allocation)
loopsim_test(test_cli)
loopsim_test(test_ode_world)
loopsim_test(test_render_golden)
target_compile_definitions(test_render_golden PRIVATE LOOPSIM_GOLDEN_DIR="${PROJECT_SOURCE_DIR}/tests/golden")
loopsim_test(test_render_pipeline)

find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(loopsim_microbench benchmarks/microbench.cpp)
  target_link_libraries(loopsim_microbench PRIVATE loopsim_sim benchmark::benchmark)
  target_compile_definitions(loopsim_microbench PRIVATE LOOPSIM_ASSETS="${LOOPSIM_ASSETS}")
endif()

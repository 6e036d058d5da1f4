find_package(GTest REQUIRED)
find_package(benchmark QUIET)

set(LOOPSIM_ASSETS ${PROJECT_SOURCE_DIR}/assets)

function(loopsim_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE loopsim_app GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE LOOPSIM_ASSETS="${LOOPSIM_ASSETS}"
                                             LOOPSIM_BIN="$<TARGET_FILE:loopsim>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

include(GoogleTest)

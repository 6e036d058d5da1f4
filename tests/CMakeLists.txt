find_package(GTest REQUIRED)
include(GoogleTest)

set(LOOPSIM_ASSETS ${PROJECT_SOURCE_DIR}/assets)

# One test executable per file, in the folder of the layer it tests, linking
# only that layer's library: loopsim_test(sim/test_foo loopsim_io) builds
# tests/sim/test_foo.cpp into test_foo.
function(loopsim_test path library)
  get_filename_component(name ${path} NAME)
  add_executable(${name} ${path}.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${library} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE LOOPSIM_ASSETS="${LOOPSIM_ASSETS}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
# A test that runs the shipped binaries.
function(loopsim_binary_test path library)
  loopsim_test(${path} ${library})
  get_filename_component(name ${path} NAME)
  target_compile_definitions(${name} PRIVATE LOOPSIM_BIN="$<TARGET_FILE:loopsim>")
  add_dependencies(${name} loopsim)
endfunction()

# --- sim: the core and the file readers (Eigen, nlohmann-json, GoogleTest) ---
# LOOPSIM_CORE_TESTS=OFF leaves them out of a full build whose core tests run
# in a core-only build beside it (scripts/test: each is compiled once).
option(LOOPSIM_CORE_TESTS "Build the core's tests (always on with LOOPSIM_CORE_ONLY)" ON)
if(LOOPSIM_CORE_TESTS OR LOOPSIM_CORE_ONLY)
foreach(t actuator_law allocation assets chain_inverse chain_kinematics chain_pack closed_chain_dynamics
          assembly dormand_prince integrators lagrange loop_constraints platform_wrench scale scene_writer simulation sincos
          solver_names graph_actuation graph_dynamics graph_examples graph_io graph_joints graph_mechanism graph_simulator
          graph_spanning_tree
          torque_distribution)
  loopsim_test(sim/test_${t} loopsim_io)
endforeach()
loopsim_test(sim/test_graph_families loopsim_io)  # the generated families of sim/model/graph_families.hpp
endif()
add_test(NAME ChainPack.IsaObjectsExportOnlyTheirEntryPoints
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DOBJECTS=$<TARGET_OBJECTS:loopsim_core>"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_isa_objects.cmake)
add_test(NAME Layout.SimLayersIncludeOnlyWhatIsBelowThem
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)

find_package(benchmark QUIET)
if(benchmark_FOUND)
  # bench_graph.cpp: the general path's cases, shared with `loopsim bench` (it needs only loopsim_io)
  add_executable(loopsim_microbench benchmarks/microbench.cpp ${PROJECT_SOURCE_DIR}/app/bench/bench_graph.cpp)
  target_link_libraries(loopsim_microbench PRIVATE loopsim_io benchmark::benchmark)
  target_compile_definitions(loopsim_microbench PRIVATE LOOPSIM_ASSETS="${LOOPSIM_ASSETS}")
endif()

if(LOOPSIM_CORE_ONLY)
  return()
endif()

# --- ode, render, app -------------------------------------------------------------
loopsim_binary_test(ode/test_ode_world loopsim_app)
loopsim_binary_test(ode/test_graph_ode_world loopsim_ode)
loopsim_test(render/test_render_golden loopsim_render)
loopsim_test(render/test_graph_view loopsim_render)
target_compile_definitions(test_render_golden PRIVATE LOOPSIM_GOLDEN_DIR="${PROJECT_SOURCE_DIR}/tests/golden")
loopsim_binary_test(render/test_render_pipeline loopsim_app)
loopsim_binary_test(render/test_plots loopsim_app)
loopsim_binary_test(render/test_mechanism_visual loopsim_app)
foreach(t bad_input bench chain_general cli csv_physics energy_balance graph_checks graph_example_scenes graph_simulate
          inspect_graph inspect_joint_graph invariance op_count output_paths simd_environment stepping write_failures)
  loopsim_binary_test(app/test_${t} loopsim_app)
endforeach()
loopsim_binary_test(app/test_view loopsim_app)  # starts its own Xvfb (scripts/deps.sh installs xvfb)
add_dependencies(test_view loopsim-view)
add_dependencies(test_cli loopsim-view)  # `loopsim view --help`

cmake_minimum_required(VERSION 3.18)

# Release flags: -O3 by default (the step is measurably faster than at -O2:
# docs/speed.md), a cache entry set before project() so that CMake's language
# setup keeps it and a user's -DCMAKE_CXX_FLAGS_RELEASE=... wins over it.
if(NOT DEFINED CACHE{CMAKE_CXX_FLAGS_RELEASE})
  set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG" CACHE STRING
    "Flags used by the CXX compiler during RELEASE builds.")
endif()

project(loopsim VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# Link-time optimization (Release only), off by default: at -O3 the binary is
# already within a few percent of the microbenchmark, and LTO elides the
# new/delete pair that test_allocation's allocation counter relies on.
option(LOOPSIM_LTO "Link-time optimization in Release builds" OFF)
if(LOOPSIM_LTO AND NOT DEFINED CMAKE_INTERPROCEDURAL_OPTIMIZATION_RELEASE)
  include(CheckIPOSupported)
  check_ipo_supported(RESULT loopsim_ipo_ok OUTPUT loopsim_ipo_msg LANGUAGES CXX)
  if(loopsim_ipo_ok)
    set(CMAKE_INTERPROCEDURAL_OPTIMIZATION_RELEASE ON)
  else()
    message(STATUS "LOOPSIM_LTO: link-time optimization not supported: ${loopsim_ipo_msg}")
  endif()
endif()
add_compile_options(-Wall -Wextra)
# GCC notes, for every 64-byte vector passed by value in the AVX-512 unit, that
# GCC 4.6 changed that ABI: those functions never cross a library boundary.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-psabi)
endif()
# Eigen's small fixed-size kernels (a 3x3 copy, a 3x3 product) forced inline
# like loopsim's own helpers (sim/math/spatial.hpp): GCC otherwise keeps some
# out of line inside the larger per-chain functions.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_definitions("EIGEN_STRONG_INLINE=inline __attribute__((always_inline))")
endif()

# LOOPSIM_CORE_ONLY: build the core (sim/{math,model,algorithm,pack,step}),
# the file readers (sim/io) and their tests only: Eigen, nlohmann-json and
# GoogleTest, no OpenGL, ODE, ImGui, GLFW or ffmpeg (docs/architecture.md).
option(LOOPSIM_CORE_ONLY "Only the core, the file readers and their tests" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)

# The chain pack (sim/pack/chain_pack.hpp): the per-chain stages of an ICTM
# evaluation on 4 (AVX2) or 8 (AVX-512) chains at once, one translation unit
# per instruction set, picked at run time from the CPU (the rest of the
# project stays at the baseline x86-64 instruction set). -ffp-contract=off:
# no a*b+c fused into one rounding, so every lane computes what the one-chain
# code does. Eigen needs -mfma beside -mavx512f (its FMA packets are not used
# there: the kernels do arithmetic only on the lane scalar).
# tests/check_isa_objects.cmake checks that these objects define nothing
# another unit could link to by mistake (every instantiation in them is in an unnamed namespace).
# Data and Model are shared by those units and the rest: Eigen's alignment
# of fixed-size members, which follows the instruction set, is held at 16
# bytes everywhere so that their layout is one (the kernels also compare
# sizeof(Data), sizeof(Model) with the caller's and refuse to run otherwise).
add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MAX_STATIC_ALIGN_BYTES=16)
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-mavx2" LOOPSIM_HAVE_AVX2)
check_cxx_compiler_flag("-mavx512f" LOOPSIM_HAVE_AVX512)
if(LOOPSIM_HAVE_AVX2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(sim/pack/chain_pack_avx2.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx2;-ffp-contract=off" COMPILE_DEFINITIONS LOOPSIM_PACK_AVX2)
  set_property(SOURCE sim/pack/chain_pack.cpp APPEND PROPERTY COMPILE_DEFINITIONS LOOPSIM_PACK_AVX2)
  if(LOOPSIM_HAVE_AVX512)
    set_source_files_properties(sim/pack/chain_pack_avx512.cpp PROPERTIES
      COMPILE_OPTIONS "-mavx512f;-mavx2;-mfma;-ffp-contract=off" COMPILE_DEFINITIONS LOOPSIM_PACK_AVX512)
    set_property(SOURCE sim/pack/chain_pack.cpp APPEND PROPERTY COMPILE_DEFINITIONS LOOPSIM_PACK_AVX512)
  endif()
endif()

# --- core: the paper's algorithms and the stepping, Eigen only -----------------
add_library(loopsim_core STATIC
  sim/model/actuator.cpp
  sim/model/model.cpp
  sim/model/scene.cpp
  sim/pack/chain_pack.cpp
  sim/pack/chain_pack_avx2.cpp
  sim/pack/chain_pack_avx512.cpp
  sim/step/simulation.cpp)
target_include_directories(loopsim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(loopsim_core PUBLIC Eigen3::Eigen)

# --- io: mechanism, scene and torque files, outputs -----------------------------
add_library(loopsim_io STATIC
  sim/io/json_reader.cpp
  sim/io/graph_io.cpp
  sim/io/graph_scene.cpp
  sim/io/graph_spanning_tree.cpp
  sim/io/mechanism_io.cpp
  sim/io/ode_settings_file.cpp
  sim/io/output_file.cpp
  sim/io/render_settings_file.cpp
  sim/io/scene_file.cpp
  sim/io/scene_writer.cpp
  sim/io/torque_csv.cpp)
target_link_libraries(loopsim_io PUBLIC loopsim_core nlohmann_json::nlohmann_json)

if(NOT LOOPSIM_CORE_ONLY)
find_package(PkgConfig REQUIRED)

# --- ode: the ODE comparison world (maximal coordinates), no graphics ---------
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
add_library(loopsim_ode STATIC
  sim/ode/ode_compare.cpp
  sim/ode/ode_world.cpp
  sim/ode/ode_world_build.cpp
  sim/ode/graph_ode_world.cpp)
target_link_libraries(loopsim_ode PUBLIC loopsim_io PRIVATE PkgConfig::ODE)

# --- draw: the drawing shared by every front end -------------------------------
# The scene, the overlay and the frame writers, compiled once and linked against
# no OpenGL library: each executable links the one whose context it makes
# current. Why two executables (loopsim with OSMesa, loopsim-view with GLFW and
# libGL) rather than one: both libraries export the same gl* symbols, and a
# process that links both sends every call to whichever the linker met first
# (shaders then "fail" with garbage logs).
# Resolving every entry point at run time (OSMesaGetProcAddress or
# glfwGetProcAddress into a table) would also work, but needs a loader for each
# gl* call of render/ and of ImGui's backend; linking the same static library
# twice keeps the drawing code free of it. `loopsim view` executes loopsim-view.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
# Debian's prebuilt ImGui OpenGL3 backend loads GL through GLX and fails under
# OSMesa: compile the shipped source against the linked library's GL entry points.
find_file(IMGUI_OPENGL3_BACKEND imgui_impl_opengl3.cpp
  PATHS /usr/share/doc/libimgui-dev/examples/backends /usr/share/imgui/backends NO_DEFAULT_PATH REQUIRED)
set_source_files_properties(${IMGUI_OPENGL3_BACKEND} PROPERTIES
  COMPILE_DEFINITIONS "IMGUI_IMPL_OPENGL_LOADER_CUSTOM;GL_GLEXT_PROTOTYPES"
  COMPILE_OPTIONS "-include;${CMAKE_CURRENT_SOURCE_DIR}/render/gl/gl.hpp;-w")
add_library(loopsim_draw STATIC
  render/gl/camera.cpp
  render/output/fast_deflate.cpp
  render/gl/frame_draw.cpp
  render/output/frame_writer.cpp
  render/gl/gl_objects.cpp
  render/gl/graph_view.cpp
  render/output/image.cpp
  render/gl/mechanism_items.cpp
  render/gl/mechanism_view.cpp
  render/gl/meshes.cpp
  render/gl/motion_bounds.cpp
  render/gl/overlay.cpp
  render/gl/overlay_plot.cpp
  render/gl/plot_history.cpp
  render/output/postprocess.cpp
  render/gl/scene_draw.cpp
  render/gl/shaders.cpp
  render/output/video.cpp
  ${IMGUI_OPENGL3_BACKEND})
target_include_directories(loopsim_draw PRIVATE /usr/include/imgui/backends)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
target_link_libraries(loopsim_draw PUBLIC loopsim_io PkgConfig::IMGUI
  PRIVATE ZLIB::ZLIB Threads::Threads PkgConfig::LIBDEFLATE)

# --- render: headless frames (OSMesa) -------------------------------------------
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_library(loopsim_render STATIC
  render/backends/context_osmesa.cpp
  render/backends/frame_renderer.cpp)
target_link_libraries(loopsim_render PUBLIC loopsim_draw PkgConfig::OSMESA)

# --- app: the loopsim executable ----------------------------------------------
add_library(loopsim_cli STATIC
  app/cli.cpp
  app/graph_csv.cpp
  app/trajectory_csv.cpp)
target_link_libraries(loopsim_cli PUBLIC loopsim_io loopsim_ode)
add_library(loopsim_app STATIC
  app/bench/bench_graph.cpp
  app/bench/bench_opcount.cpp
  app/bench/bench_plot.cpp
  app/bench/bench_report.cpp
  app/bench/bench_sweep.cpp
  app/commands/cmd_bench.cpp
  app/commands/cmd_inspect.cpp
  app/commands/inspect_graph.cpp
  app/commands/simulate_graph.cpp
  app/commands/cmd_render.cpp
  app/commands/cmd_simulate.cpp
  app/commands/cmd_view.cpp
  app/commands/render_loop.cpp)
target_link_libraries(loopsim_app PUBLIC loopsim_cli loopsim_io loopsim_ode loopsim_render)
target_include_directories(loopsim_app PRIVATE /usr/include/imgui/backends)
set_source_files_properties(app/commands/cmd_bench.cpp PROPERTIES
  COMPILE_DEFINITIONS "LOOPSIM_ASSETS_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/assets\"")

add_executable(loopsim app/main.cpp)
target_link_libraries(loopsim PRIVATE loopsim_app)

# --- view: the interactive window (GLFW, libGL through GLX) --------------------
# LOOPSIM_BUILD_VIEW=OFF leaves it out (scripts/run: a first result needs no window).
option(LOOPSIM_BUILD_VIEW "Build loopsim-view, the interactive window (GLFW)" ON)
if(LOOPSIM_BUILD_VIEW)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(LIBGL REQUIRED IMPORTED_TARGET gl)
add_library(loopsim_window STATIC
  render/backends/context_glfw.cpp)
target_link_libraries(loopsim_window PUBLIC loopsim_draw PkgConfig::GLFW PkgConfig::LIBGL)
add_executable(loopsim-view
  app/view/main.cpp
  app/view/graph_panel.cpp
  app/view/graph_viewer.cpp
  app/view/viewer.cpp
  app/view/viewer_base.cpp
  app/view/view_input.cpp
  app/view/view_output.cpp
  app/view/view_panel.cpp
  app/view/view_script.cpp)
target_include_directories(loopsim-view PRIVATE /usr/include/imgui/backends)
target_link_libraries(loopsim-view PRIVATE loopsim_cli loopsim_window loopsim_draw)
endif()
endif()

# --- tests and benchmarks -------------------------------------------------------
option(LOOPSIM_BUILD_TESTS "Build the tests" ON)
if(LOOPSIM_BUILD_TESTS AND NOT LOOPSIM_CORE_ONLY AND NOT LOOPSIM_BUILD_VIEW)
  message(FATAL_ERROR "LOOPSIM_BUILD_TESTS needs LOOPSIM_BUILD_VIEW=ON (the viewer's tests), or LOOPSIM_CORE_ONLY=ON")
endif()
if(LOOPSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

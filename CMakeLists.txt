cmake_minimum_required(VERSION 3.18)

# Release flags: the project's default, set as a cache entry before project()
# so that CMake's language setup keeps it and a user's
# -DCMAKE_CXX_FLAGS_RELEASE=... (or an edit in the cache) wins over it.
# (A plain set() after project() shadowed the user's value.)
# -O3 rather than -O2: issue 11 measured one Stewart ictm evaluation at
# 5.07 us (-O2) against 4.04 us (-O3), rk4 step 20.3 -> 16.4 us; with -O3
# the microbenchmark here gave 4.5 us per evaluation (README "Speed").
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

# Link-time optimization (Release only), off by default. Measured on the
# loaded 2-core machine (stewart-track, rk4 with projection, `loopsim
# simulate` ns/step, 3 interleaved runs): -O3 25.4-25.6 us, -O3 + LTO
# 23.6-24.3 us; microbenchmark rk4/projection step 23.9 -> 23.2 us. At -O3
# the shipped binary is already within 3% of the microbenchmark (the 25% gap
# of issue 11 was at -O2), so LTO is not needed to inline the small helpers.
# It stays off because with it test_allocation's CounterSeesAllocations
# fails (a new/delete pair is elided, so the allocation counter that the
# no-allocation tests rely on no longer sees it), and the full build takes
# 9.7 instead of 8.6 min. -DLOOPSIM_LTO=ON turns it on.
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
# Eigen's small fixed-size kernels (a 3x3 copy, a 3x3 product) forced inline
# like loopsim's own helpers (sim/math/spatial.hpp): GCC otherwise keeps some out
# of line inside the larger per-chain functions (8% of a planar evaluation's
# samples in one 3x3 copy). Measured (microbenchmark, interleaved): Stewart
# ictm evaluation 2.90 -> 2.79 us, rk4 step 12.8 -> 12.4 us, shoulder
# evaluation 0.74 -> 0.69 us.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_definitions("EIGEN_STRONG_INLINE=inline __attribute__((always_inline))")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)

# --- sim: the paper's method, no graphics ------------------------------------
add_library(loopsim_sim STATIC
  sim/model/actuator.cpp
  sim/io/json_reader.cpp
  sim/io/mechanism_io.cpp
  sim/model/model.cpp
  sim/io/output_file.cpp
  sim/io/ode_settings_file.cpp
  sim/io/render_settings_file.cpp
  sim/io/scene_file.cpp
  sim/io/scene_writer.cpp
  sim/step/simulation.cpp
  sim/pack/chain_pack.cpp
  sim/pack/chain_pack_avx2.cpp
  sim/pack/chain_pack_avx512.cpp)
target_include_directories(loopsim_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(loopsim_sim PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)

# The chain pack (sim/pack/chain_pack.hpp): the per-chain stages of an ICTM
# evaluation on 4 (AVX2) or 8 (AVX-512) chains at once, one translation unit
# per instruction set, picked at run time from the CPU (the rest of the
# project stays at the baseline x86-64 instruction set). -ffp-contract=off:
# no a*b+c fused into one rounding, so every lane computes what the one-chain
# code does. Eigen needs -mfma beside -mavx512f (its FMA packets are not used
# there: the kernels do arithmetic only on the lane scalar).
# test_chain_pack checks that these objects define nothing another unit could
# link to by mistake (every instantiation in them is in an unnamed namespace).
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

# --- ode: the ODE comparison world (maximal coordinates), no graphics ---------
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
add_library(loopsim_ode STATIC
  sim/ode/ode_compare.cpp
  sim/ode/ode_world.cpp)
target_link_libraries(loopsim_ode PUBLIC loopsim_sim PRIVATE PkgConfig::ODE)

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
  COMPILE_OPTIONS "-include;${CMAKE_CURRENT_SOURCE_DIR}/render/gl.hpp;-w")
add_library(loopsim_draw STATIC
  render/camera.cpp
  render/frame_draw.cpp
  render/frame_writer.cpp
  render/gl_objects.cpp
  render/image.cpp
  render/mechanism_view.cpp
  render/meshes.cpp
  render/overlay.cpp
  render/plot_history.cpp
  render/postprocess.cpp
  render/scene_draw.cpp
  render/video.cpp
  ${IMGUI_OPENGL3_BACKEND})
target_include_directories(loopsim_draw PRIVATE /usr/include/imgui/backends)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
target_link_libraries(loopsim_draw PUBLIC loopsim_sim PkgConfig::IMGUI
  PRIVATE ZLIB::ZLIB Threads::Threads PkgConfig::LIBDEFLATE)

# --- render: headless frames (OSMesa) -------------------------------------------
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_library(loopsim_render STATIC
  render/context_osmesa.cpp
  render/frame_renderer.cpp)
target_link_libraries(loopsim_render PUBLIC loopsim_draw PkgConfig::OSMESA)

# --- app: the loopsim executable ----------------------------------------------
add_library(loopsim_cli STATIC
  app/cli.cpp
  app/trajectory_csv.cpp)
target_link_libraries(loopsim_cli PUBLIC loopsim_sim loopsim_ode)
add_library(loopsim_app STATIC
  app/bench_opcount.cpp
  app/bench_plot.cpp
  app/bench_sweep.cpp
  app/cmd_bench.cpp
  app/cmd_inspect.cpp
  app/cmd_render.cpp
  app/cmd_simulate.cpp
  app/cmd_view.cpp)
target_link_libraries(loopsim_app PUBLIC loopsim_cli loopsim_sim loopsim_ode loopsim_render)
target_include_directories(loopsim_app PRIVATE /usr/include/imgui/backends)
set_source_files_properties(app/cmd_bench.cpp PROPERTIES
  COMPILE_DEFINITIONS "LOOPSIM_ASSETS_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/assets\"")

add_executable(loopsim app/main.cpp)
target_link_libraries(loopsim PRIVATE loopsim_app)

# --- view: the interactive window (GLFW, libGL through GLX) --------------------
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(LIBGL REQUIRED IMPORTED_TARGET gl)
add_library(loopsim_window STATIC
  render/context_glfw.cpp)
target_link_libraries(loopsim_window PUBLIC loopsim_draw PkgConfig::GLFW PkgConfig::LIBGL)
add_executable(loopsim-view
  app/view/main.cpp
  app/view/viewer.cpp
  app/view/view_input.cpp
  app/view/view_output.cpp
  app/view/view_panel.cpp
  app/view/view_script.cpp)
target_include_directories(loopsim-view PRIVATE /usr/include/imgui/backends)
target_link_libraries(loopsim-view PRIVATE loopsim_cli loopsim_window loopsim_draw)

# --- tests and benchmarks -------------------------------------------------------
option(LOOPSIM_BUILD_TESTS "Build the tests" ON)
if(LOOPSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

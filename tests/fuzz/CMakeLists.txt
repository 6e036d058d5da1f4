# The libFuzzer target (clang only), configured on its own by build.sh; it
# compiles the readers' sources directly, with ASan and UBSan.
cmake_minimum_required(VERSION 3.18)
project(loopsim_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
get_filename_component(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
add_executable(fuzz_loaders fuzz_loaders.cpp
  ${ROOT}/sim/model/actuator.cpp ${ROOT}/sim/model/scene.cpp ${ROOT}/sim/io/torque_csv.cpp ${ROOT}/sim/io/json_reader.cpp ${ROOT}/sim/io/graph_io.cpp ${ROOT}/sim/io/graph_spanning_tree.cpp ${ROOT}/sim/io/graph_scene.cpp ${ROOT}/sim/io/mechanism_io.cpp ${ROOT}/sim/io/ode_settings_file.cpp
  ${ROOT}/sim/io/render_settings_file.cpp ${ROOT}/sim/io/scene_file.cpp ${ROOT}/sim/pack/chain_pack.cpp ${ROOT}/app/cli.cpp ${ROOT}/app/view/view_script.cpp)
target_include_directories(fuzz_loaders PRIVATE ${ROOT})
target_link_libraries(fuzz_loaders PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
set(SAN -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
target_compile_options(fuzz_loaders PRIVATE ${SAN} -O1 -g)
target_link_options(fuzz_loaders PRIVATE ${SAN})
target_compile_definitions(fuzz_loaders PRIVATE LOOPSIM_ASSETS="${ROOT}/assets"
                                                LOOPSIM_FUZZ_SEEDS="${CMAKE_CURRENT_SOURCE_DIR}/seeds")

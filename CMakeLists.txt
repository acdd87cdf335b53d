cmake_minimum_required(VERSION 3.25)
project(roadschool VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ROADSCHOOL_WERROR "Treat warnings in our code as errors" ON)
option(ROADSCHOOL_BUILD_TESTS "Build the tests" ON)
option(ROADSCHOOL_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

find_package(PkgConfig REQUIRED)
find_package(SUMO REQUIRED CONFIG)         # SUMO::libsumocpp
find_package(box2d 2.4 REQUIRED CONFIG)    # box2d::box2d
find_package(pugixml REQUIRED CONFIG)
find_package(yaml-cpp REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)

# python: the `roadschool` Python module and `python:` agents (pybind11 from Debian, Debian's
# python3 with numpy). Off, or without pybind11, nothing else changes and no code needs Python.
option(ROADSCHOOL_PYTHON "Build the Python module (Env, agents, datasets) and python: agents" ON)
if(ROADSCHOOL_PYTHON)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)  # Debian's, with python3-numpy, -h5py, -torch
  endif()
  find_package(Python3 3.9 COMPONENTS Interpreter Development NumPy)
  find_package(pybind11 2.10 CONFIG)
  if(NOT Python3_FOUND OR NOT pybind11_FOUND)
    message(WARNING "roadschool: no Python module (needs pybind11-dev, python3-dev, python3-numpy: scripts/install-deps)")
    set(ROADSCHOOL_PYTHON OFF)
  else()
    # the module's shared library links the static module libraries: they are compiled as
    # position-independent code (-fno-semantic-interposition keeps GCC's inlining as without it)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  endif()
endif()

# warnings for our own code only
add_library(roadschool_warnings INTERFACE)
target_compile_options(roadschool_warnings INTERFACE -Wall -Wextra -Wpedantic
  # GCC 12 reports false -Wrestrict on std::string concatenation (GCC bug 105329)
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(ROADSCHOOL_PYTHON AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(roadschool_warnings INTERFACE -fno-semantic-interposition)
endif()
if(ROADSCHOOL_WERROR)
  target_compile_options(roadschool_warnings INTERFACE -Werror)
endif()

# SUMO's data folder (tools, shipped example networks), from its CMake package
get_filename_component(ROADSCHOOL_SUMO_HOME "${SUMO_DIR}/.." ABSOLUTE)
set(ROADSCHOOL_MAPS_DIR "${CMAKE_BINARY_DIR}/maps")

# one static library per module; each third-party library is private to one module
function(roadschool_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(roadschool_${name} STATIC ${M_SOURCES})
  target_include_directories(roadschool_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include
                             PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(roadschool_${name} PUBLIC ${M_DEPS} PRIVATE ${M_PRIVATE_DEPS} roadschool_warnings)
endfunction()

roadschool_module(core SOURCES src/core/core.cc src/core/kernels.cc src/core/process.cc)
roadschool_module(map SOURCES src/map/network.cc src/map/lane_path.cc src/map/signals.cc src/map/carla_routes.cc
                  DEPS roadschool_core PRIVATE_DEPS pugixml::pugixml)
roadschool_module(traffic SOURCES src/traffic/traffic.cc
                  DEPS roadschool_map PRIVATE_DEPS SUMO::libsumocpp)
roadschool_module(vehicle SOURCES src/vehicle/physics.cc
                  DEPS roadschool_core PRIVATE_DEPS box2d::box2d)
roadschool_module(sim SOURCES src/sim/world.cc src/sim/events.cc src/sim/ego_in_the_way.cc
                  DEPS roadschool_map roadschool_traffic roadschool_vehicle)
roadschool_module(planner SOURCES src/planner/control.cc src/planner/teacher.cc src/planner/teacher_detour.cc
                  src/planner/style.cc DEPS roadschool_sim)
roadschool_module(agents SOURCES src/agents/agent.cc src/agents/builtin.cc src/agents/observer.cc src/agents/radar.cc DEPS roadschool_planner roadschool_render)
roadschool_module(io SOURCES src/io/suite.cc src/io/carla_import.cc DEPS roadschool_sim PRIVATE_DEPS roadschool_planner yaml-cpp)
target_compile_definitions(roadschool_io PRIVATE
  ROADSCHOOL_DEFAULT_MAPS_DIR="${ROADSCHOOL_MAPS_DIR}"
  ROADSCHOOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ROADSCHOOL_SUMO_HOME="${ROADSCHOOL_SUMO_HOME}")
roadschool_module(eval SOURCES src/eval/criteria.cc src/eval/results.cc src/eval/runlog.cc
                  src/eval/runner.cc src/eval/episode.cc src/eval/leaderboard.cc
                  DEPS roadschool_io roadschool_agents PRIVATE_DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(roadschool_eval PRIVATE ROADSCHOOL_VERSION="${PROJECT_VERSION}")
add_executable(roadschool src/cli/main.cc src/cli/maps.cc src/cli/drive.cc src/cli/bench_verb.cc
  src/cli/eval_verbs.cc src/cli/carla.cc)
target_link_libraries(roadschool PRIVATE roadschool_bench CLI11::CLI11 roadschool_warnings)
target_compile_definitions(roadschool PRIVATE ROADSCHOOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           ROADSCHOOL_VERSION="${PROJECT_VERSION}")

# ---- rendering and media: BEV and camera views (OSMesa), videos and images (OpenCV) ----
# OSMesa (llvmpipe, offscreen OpenGL) is private to render/, OpenCV to the media part of io/;
# their public headers include neither. GL entry points come from OSMesaGetProcAddress: never
# link libGL / OpenGL::GL. See docs/rendering.md.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
roadschool_module(render SOURCES src/render/context.cc src/render/geometry.cc src/render/scene.cc
                  src/render/renderer.cc src/render/bev.cc src/render/camera.cc src/render/conditions.cc
                  src/render/hud.cc
                  DEPS roadschool_sim PRIVATE_DEPS PkgConfig::OSMESA)
roadschool_module(media SOURCES src/io/image.cc src/io/video.cc src/io/run_video.cc
                  DEPS roadschool_render roadschool_agents PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
target_sources(roadschool PRIVATE src/cli/snapshot.cc src/cli/render_log.cc)

# learn: teacher datasets and students (HDF5 and libtorch are private to it; torch/torch.h is
# included by model.cc, train.cc and gail_torch.cc only, ~15 s of compile each). The torch part is a plugin
# opened on first use (src/learn/torch_plugin.h): linked in, libtorch cost every process 0.6 s.
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
find_package(ZLIB REQUIRED)  # HDF5's deflate: frames kept compressed in memory are inflated with it
find_package(Torch REQUIRED CONFIG)
add_library(roadschool_torch MODULE src/learn/model.cc src/learn/train.cc src/learn/frames.cc src/learn/generative.cc
            src/learn/gail_torch.cc)
target_include_directories(roadschool_torch PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(roadschool_torch PRIVATE PkgConfig::HDF5 ZLIB::ZLIB ${TORCH_LIBRARIES} roadschool_warnings)
target_link_options(roadschool_torch PRIVATE -Wl,-Bsymbolic -Wl,--no-undefined)
roadschool_module(learn SOURCES src/learn/dataset.cc src/learn/collect.cc src/learn/frames.cc
                  src/learn/torch_facade.cc src/learn/student_agent.cc src/learn/generative.cc src/learn/gail.cc
                  DEPS roadschool_agents roadschool_io roadschool_eval PRIVATE_DEPS PkgConfig::HDF5 ZLIB::ZLIB ${CMAKE_DL_LIBS})
target_compile_definitions(roadschool_learn PRIVATE ROADSCHOOL_TORCH_PLUGIN="$<TARGET_FILE:roadschool_torch>")
add_dependencies(roadschool_learn roadschool_torch)
target_sources(roadschool PRIVATE src/cli/collect.cc src/cli/train.cc src/cli/dagger.cc src/cli/gail.cc)
target_link_libraries(roadschool PRIVATE roadschool_learn)
# bench: the throughput measurements behind `roadschool bench` (co-simulation, agents, eval,
# rendering, students); cli/bench_verb.cc parses its options and calls it
roadschool_module(bench SOURCES src/bench/bench.cc src/bench/agent_bench.cc src/bench/render_bench.cc
                  src/bench/learn_bench.cc
                  DEPS roadschool_eval roadschool_media roadschool_learn PRIVATE_DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(roadschool_bench PRIVATE ROADSCHOOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# libsumocpp pulls in libGL.so.1: OSMesa goes first on the link line of a binary with both
get_target_property(roadschool_exe_libs roadschool LINK_LIBRARIES)
set_property(TARGET roadschool PROPERTY LINK_LIBRARIES PkgConfig::OSMESA ${roadschool_exe_libs})
# ---- end of rendering and media ----

# maps: SUMO plain-XML sources compiled by netconvert (a warning fails the build)
file(GLOB ROADSCHOOL_MAP_CONFIGS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/maps/*/*.netccfg)
set(ROADSCHOOL_NETS)
foreach(cfg ${ROADSCHOOL_MAP_CONFIGS})
  get_filename_component(name ${cfg} NAME_WE)
  get_filename_component(dir ${cfg} DIRECTORY)
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*.xml)
  set(net ${ROADSCHOOL_MAPS_DIR}/${name}.net.xml)
  add_custom_command(OUTPUT ${net}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${ROADSCHOOL_MAPS_DIR}
    COMMAND ${CMAKE_COMMAND} -E env SUMO_HOME=${ROADSCHOOL_SUMO_HOME}
            ${PROJECT_SOURCE_DIR}/scripts/build-map ${cfg} ${net}
    DEPENDS ${cfg} ${sources} ${PROJECT_SOURCE_DIR}/scripts/build-map
    COMMENT "netconvert: map ${name}")
  list(APPEND ROADSCHOOL_NETS ${net})
endforeach()
add_custom_target(roadschool_maps ALL DEPENDS ${ROADSCHOOL_NETS})

if(ROADSCHOOL_PYTHON)
  add_subdirectory(src/python)
endif()

if(ROADSCHOOL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROADSCHOOL_BUILD_BENCHMARKS)
  add_subdirectory(benchmark)
endif()

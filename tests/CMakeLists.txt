find_package(GTest REQUIRED)
include(GoogleTest)

# one test program per module, linking only the libraries it tests and uses (LIBS; OSMesa first
# where render/ is among them: libsumocpp pulls in libGL.so.1); RUNS_CLI: it runs the roadschool
# binary, which is then built first. They share the helpers in test_util.h.
function(roadschool_test name)
  cmake_parse_arguments(T "RUNS_CLI" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS} ${CMAKE_CURRENT_SOURCE_DIR}/pin_kernels.cc)
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main roadschool_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src
                             ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE ROADSCHOOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             ROADSCHOOL_BINARY="$<TARGET_FILE:roadschool>"
                             ROADSCHOOL_MAPS_DIR="${ROADSCHOOL_MAPS_DIR}"
                             ROADSCHOOL_SUMO_HOME="${ROADSCHOOL_SUMO_HOME}")
  add_dependencies(${name} roadschool_maps)
  if(T_RUNS_CLI)
    add_dependencies(${name} roadschool)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

set(WITH_GL PkgConfig::OSMESA)
roadschool_test(core_test core/rng_test.cc core/types_test.cc LIBS roadschool_core)
roadschool_test(map_test map/network_test.cc map/lane_path_test.cc map/signals_test.cc LIBS roadschool_map pugixml::pugixml)
roadschool_test(traffic_test traffic/traffic_test.cc LIBS ${WITH_GL} roadschool_traffic roadschool_agents)
roadschool_test(vehicle_test vehicle/physics_test.cc LIBS roadschool_vehicle)
roadschool_test(sim_test sim/world_test.cc sim/events_test.cc LIBS ${WITH_GL} roadschool_sim roadschool_agents)
roadschool_test(io_test io/suite_test.cc io/carla_import_test.cc RUNS_CLI LIBS roadschool_io)
roadschool_test(agents_test agents/builtin_test.cc agents/radar_test.cc LIBS ${WITH_GL} roadschool_agents)
roadschool_test(cli_test cli/cli_test.cc cli/kernels_test.cc RUNS_CLI LIBS roadschool_core)
roadschool_test(planner_test planner/teacher_test.cc planner/teacher_events_test.cc planner/style_test.cc LIBS ${WITH_GL} roadschool_planner roadschool_eval)
roadschool_test(learn_test learn/dataset_test.cc learn/collect_test.cc learn/student_test.cc learn/determinism_test.cc
                learn/generative_test.cc learn/bev_teacher_test.cc learn/gail_test.cc
                RUNS_CLI LIBS ${WITH_GL} roadschool_learn roadschool_media)
roadschool_test(eval_test eval/criteria_test.cc eval/runner_test.cc eval/leaderboard_test.cc
                eval/runlog_test.cc eval/results_test.cc eval/conformance_test.cc RUNS_CLI
                LIBS ${WITH_GL} roadschool_eval roadschool_learn roadschool_media)
# the readers of user files, fuzzed (a few seconds here; longer with make fuzz: FUZZ_SECONDS per target)
roadschool_test(fuzz_test fuzz/fuzz_test.cc RUNS_CLI LIBS ${WITH_GL} roadschool_eval)
roadschool_test(render_test render/render_test.cc render/geometry_test.cc render/media_test.cc RUNS_CLI
                LIBS ${WITH_GL} roadschool_render roadschool_media)
# the worker pool: links the core module alone
roadschool_test(process_test core/process_test.cc LIBS roadschool_core)
# the Slurm recipes (scripts/slurm) under a real single-node Slurm that the test starts and stops
# (docs/cluster.md); skipped, with the reason, where it cannot start one (not root, no packages)
add_test(NAME cluster_slurm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cluster/slurm_test.sh $<TARGET_FILE:roadschool>
         ${PROJECT_SOURCE_DIR})
set_tests_properties(cluster_slurm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 420 LABELS cluster)
# the Python module (src/python): Env, python: agents, datasets
if(ROADSCHOOL_PYTHON)
  add_subdirectory(python)
endif()

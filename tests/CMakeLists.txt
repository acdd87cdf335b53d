find_package(GTest REQUIRED)
include(GoogleTest)

# one test program per module; they share the scenario builders in test_util.h
function(roadschool_test name)
  add_executable(${name} ${ARGN} ${CMAKE_CURRENT_SOURCE_DIR}/pin_kernels.cc)
  target_link_libraries(${name} PRIVATE roadschool_tools GTest::gtest_main roadschool_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE ROADSCHOOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             ROADSCHOOL_BINARY="$<TARGET_FILE:roadschool>")
  add_dependencies(${name} roadschool_maps roadschool)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

roadschool_test(map_test map/network_test.cc map/lane_path_test.cc)
roadschool_test(traffic_test traffic/traffic_test.cc)
roadschool_test(vehicle_test vehicle/physics_test.cc)
roadschool_test(sim_test sim/world_test.cc)
roadschool_test(io_test io/suite_test.cc)
roadschool_test(agents_test agents/builtin_test.cc agents/radar_test.cc)
roadschool_test(cli_test cli/cli_test.cc cli/kernels_test.cc)
roadschool_test(planner_test planner/teacher_test.cc)
roadschool_test(learn_test learn/dataset_test.cc learn/collect_test.cc learn/student_test.cc learn/determinism_test.cc)
target_link_libraries(learn_test PRIVATE roadschool_learn)
roadschool_test(eval_test eval/criteria_test.cc eval/runner_test.cc eval/leaderboard_test.cc
                eval/runlog_test.cc eval/results_test.cc)
# the readers of user files, fuzzed (a few seconds here; longer with make fuzz: FUZZ_SECONDS per target)
roadschool_test(fuzz_test fuzz/fuzz_test.cc)
roadschool_test(render_test render/render_test.cc render/geometry_test.cc render/media_test.cc)

# the worker pool: links the core module alone
add_executable(process_test core/process_test.cc)
target_link_libraries(process_test PRIVATE roadschool_core GTest::gtest_main roadschool_warnings)
gtest_discover_tests(process_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

find_package(benchmark REQUIRED CONFIG)
add_executable(cosim_benchmark cosim_benchmark.cc)
target_link_libraries(cosim_benchmark PRIVATE roadschool_io roadschool_agents benchmark::benchmark roadschool_warnings)
target_compile_definitions(cosim_benchmark PRIVATE ROADSCHOOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cosim_benchmark roadschool_maps)

# rendering (OSMesa first on the link line: libsumocpp pulls in libGL.so.1)
add_executable(render_benchmark render_benchmark.cc)
target_link_libraries(render_benchmark PRIVATE PkgConfig::OSMESA roadschool_io roadschool_agents benchmark::benchmark
                      roadschool_warnings)
target_compile_definitions(render_benchmark PRIVATE ROADSCHOOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(render_benchmark roadschool_maps)

# students: training and inference speed (libtorch)
add_executable(learn_benchmark learn_benchmark.cc)
target_link_libraries(learn_benchmark PRIVATE roadschool_learn benchmark::benchmark roadschool_warnings)

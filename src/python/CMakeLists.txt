# python: the `roadschool` Python package (python/roadschool/*.py) with its compiled part,
# roadschool._roadschool (the Env and C++ routes from Python), and the interpreter embedded in
# the roadschool program for python: agents. pybind11 is included here and nowhere else.
# Built into ${CMAKE_BINARY_DIR}/python: PYTHONPATH=build/python /usr/bin/python3 -c "import roadschool"
set(ROADSCHOOL_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
set(ROADSCHOOL_PYTHON_DIR ${ROADSCHOOL_PYTHON_DIR} PARENT_SCOPE)

# the pure-Python part, copied next to the compiled one
file(GLOB ROADSCHOOL_PY_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/roadschool/*.py)
set(ROADSCHOOL_PY_COPIES)
foreach(src ${ROADSCHOOL_PY_SOURCES})
  get_filename_component(name ${src} NAME)
  set(copy ${ROADSCHOOL_PYTHON_DIR}/roadschool/${name})
  add_custom_command(OUTPUT ${copy} COMMAND ${CMAKE_COMMAND} -E copy ${src} ${copy} DEPENDS ${src})
  list(APPEND ROADSCHOOL_PY_COPIES ${copy})
endforeach()
add_custom_target(roadschool_python_files ALL DEPENDS ${ROADSCHOOL_PY_COPIES})

# the extension module; the static module libraries' symbols stay inside it
pybind11_add_module(roadschool_python MODULE module.cc env.cc convert.cc agent.cc)
set_target_properties(roadschool_python PROPERTIES OUTPUT_NAME _roadschool
                      LIBRARY_OUTPUT_DIRECTORY ${ROADSCHOOL_PYTHON_DIR}/roadschool)
target_include_directories(roadschool_python PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(roadschool_python PRIVATE PkgConfig::OSMESA roadschool_eval roadschool_learn roadschool_warnings)
target_link_options(roadschool_python PRIVATE -Wl,--exclude-libs,ALL)
target_compile_definitions(roadschool_python PRIVATE ROADSCHOOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           ROADSCHOOL_PYTHON_DIR="${ROADSCHOOL_PYTHON_DIR}")
add_dependencies(roadschool_python roadschool_python_files roadschool_maps)

# python: agents, in the roadschool program (src/cli/main.cc registers them)
add_library(roadschool_pyagent STATIC agent.cc convert.cc)
target_include_directories(roadschool_pyagent PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(roadschool_pyagent PUBLIC roadschool_agents PRIVATE pybind11::embed roadschool_warnings)
set_target_properties(roadschool_pyagent PROPERTIES CXX_VISIBILITY_PRESET hidden)
target_compile_definitions(roadschool_pyagent PRIVATE ROADSCHOOL_PYTHON_DIR="${ROADSCHOOL_PYTHON_DIR}")
target_link_libraries(roadschool PRIVATE roadschool_pyagent)
target_compile_definitions(roadschool PRIVATE ROADSCHOOL_WITH_PYTHON=1)
add_dependencies(roadschool roadschool_python_files)

# python.* of `roadschool bench`: python/roadschool/bench.py run by Debian's python3
target_sources(roadschool_bench PRIVATE ${PROJECT_SOURCE_DIR}/src/bench/python_bench.cc)
target_compile_definitions(roadschool_bench PRIVATE ROADSCHOOL_PYTHON_BENCH=1
                           ROADSCHOOL_PYTHON_DIR="${ROADSCHOOL_PYTHON_DIR}" ROADSCHOOL_PYTHON_EXE="${Python3_EXECUTABLE}")
add_dependencies(roadschool_bench roadschool_python)

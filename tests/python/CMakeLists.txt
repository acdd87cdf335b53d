# the Python module's tests (unittest, Debian's python3): they import the build tree's roadschool
# package and run the roadschool program
foreach(name env agents data examples)
  add_test(NAME python_${name} COMMAND ${Python3_EXECUTABLE} -m unittest -v test_${name}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python_${name} PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${ROADSCHOOL_PYTHON_DIR};ROADSCHOOL_BINARY=$<TARGET_FILE:roadschool>;ROADSCHOOL_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()

# The Python module: build/python/ricci (import with PYTHONPATH=build/python).
# Debian's interpreter (with python3-numpy and python3-pybind11), not one earlier on PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "Python module skipped: needs python3-dev and python3-pybind11 (scripts/install-deps.sh)")
  return()
endif()
pybind11_add_module(_ricci module.cpp)
target_link_libraries(_ricci PRIVATE ricci ricci_app fmt::fmt)
set(RICCI_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/ricci)
set_target_properties(_ricci PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${RICCI_PYTHON_DIR})
configure_file(ricci/__init__.py ${RICCI_PYTHON_DIR}/__init__.py COPYONLY)

# Debian's layout: PREFIX/lib/python3.X/dist-packages is on sys.path for PREFIX = /usr/local.
set(RICCI_PY_SITE lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
install(TARGETS _ricci LIBRARY DESTINATION ${RICCI_PY_SITE}/ricci)
install(FILES ricci/__init__.py DESTINATION ${RICCI_PY_SITE}/ricci)

if(BUILD_TESTING)
  add_test(NAME python_ricci
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_ricci PROPERTIES ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;RICCI_CLI=$<TARGET_FILE:ricci_cli>;RICCI_TEST_DATA=${CMAKE_SOURCE_DIR}/tests/data;RICCI_SHARED_MESHES=${RICCI_SHARED_MESHES_DIR}")
endif()

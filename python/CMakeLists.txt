# The Python module gridrl (docs/python.md): a pybind11 extension gridrl._core plus the pure-
# Python package around it, laid out in build/python so that PYTHONPATH=build/python imports it.
# Only Torch-free libraries are linked: the module builds and runs with GRIDRL_WITH_TORCH=OFF.

# Under AddressSanitizer the extension could only load with libasan preloaded into python3;
# the sanitized build skips the module rather than fail at import.
if(GRIDRL_SANITIZE)
  message(STATUS "gridrl Python module: skipped under GRIDRL_SANITIZE")
  return()
endif()

# Debian's interpreter: on these machines another python3 (without NumPy) may come first on PATH.
if(NOT DEFINED Python3_EXECUTABLE)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 CONFIG REQUIRED)

# The static libraries end up inside a shared object, so they must be position independent.
set(GRIDRL_PY_LIBS gridrl_common gridrl_model gridrl_dss gridrl_powerflow gridrl_feeders
    gridrl_session gridrl_data gridrl_env gridrl_control gridrl_oracle gridrl_problem)
set_target_properties(${GRIDRL_PY_LIBS} PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(GRIDRL_PY_DIR ${PROJECT_BINARY_DIR}/python/gridrl)
file(GLOB GRIDRL_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
# NO_EXTRAS: no -flto, so that the warnings (-Werror) are those of a plain -O2 compile, as
# other pybind11 versions and build types would give (with LTO they surface only at link).
pybind11_add_module(gridrl_python MODULE NO_EXTRAS ${GRIDRL_PY_SOURCES})
target_compile_options(gridrl_python PRIVATE ${GRIDRL_WARNINGS})
target_include_directories(gridrl_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(gridrl_python PRIVATE ${GRIDRL_PY_LIBS})
set_target_properties(gridrl_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY
                      ${GRIDRL_PY_DIR})

# The pure-Python files, copied next to the extension whenever they change.
file(GLOB GRIDRL_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gridrl/*.py)
set(GRIDRL_PY_COPIES)
foreach(f ${GRIDRL_PY_FILES})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${GRIDRL_PY_DIR}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${f}
                     ${GRIDRL_PY_DIR}/${name} DEPENDS ${f})
  list(APPEND GRIDRL_PY_COPIES ${GRIDRL_PY_DIR}/${name})
endforeach()
add_custom_target(gridrl_python_files ALL DEPENDS ${GRIDRL_PY_COPIES})
add_dependencies(gridrl_python gridrl_python_files)

# gridrl._policy: trained policy directories as controllers (gridrl.Policy). A second module,
# linking the learning and so Torch, so that gridrl._core stays Torch-free; without Torch the
# package raises a clear error when a Policy is made.
if(GRIDRL_WITH_TORCH)
  set_target_properties(gridrl_rl PROPERTIES POSITION_INDEPENDENT_CODE ON)
  pybind11_add_module(gridrl_python_policy MODULE NO_EXTRAS
                      ${CMAKE_CURRENT_SOURCE_DIR}/src/policy/policy.cc)
  target_compile_options(gridrl_python_policy PRIVATE ${GRIDRL_WARNINGS})
  target_link_libraries(gridrl_python_policy PRIVATE gridrl_rl gridrl_problem gridrl_common
                        nlohmann_json::nlohmann_json)
  set_target_properties(gridrl_python_policy PROPERTIES OUTPUT_NAME _policy
                        LIBRARY_OUTPUT_DIRECTORY ${GRIDRL_PY_DIR})
  add_dependencies(gridrl_python_policy gridrl_python_files)
endif()

if(GRIDRL_TESTS)
  # The interpreter the tests run on: Debian's python3, or (scripts/setup) a virtual environment
  # over it that adds gymnasium, pettingzoo and stable-baselines3 for the peers' checkers.
  set(GRIDRL_TEST_PYTHON ${Python3_EXECUTABLE} CACHE FILEPATH "Python that runs python/tests")
  add_test(NAME python_tests
           COMMAND ${GRIDRL_TEST_PYTHON} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_tests PROPERTIES ENVIRONMENT
                       "PYTHONPATH=${PROJECT_BINARY_DIR}/python;GRIDRL_BINARY_DIR=${PROJECT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1;GRIDRL_CACHE_DIR=${PROJECT_BINARY_DIR}/test-cache"
                       TIMEOUT 600)
endif()

find_package(GTest REQUIRED)
include(GoogleTest)

# The tests of every module; those of the learning only with LibTorch.
file(GLOB_RECURSE GRIDRL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
# tests/alloc is an executable of its own (below).
list(FILTER GRIDRL_TEST_SOURCES EXCLUDE REGEX "/alloc/")
if(NOT GRIDRL_WITH_TORCH)
  list(FILTER GRIDRL_TEST_SOURCES EXCLUDE REGEX "/rl/")
endif()
# The interpreter that runs OpenDSS itself (dss-python) for the time-series comparisons:
# scripts/setup's virtual environment when it has it, else Debian's python3 (those tests skip).
if(GRIDRL_TEST_PYTHON)
  set(GRIDRL_OPENDSS_PYTHON ${GRIDRL_TEST_PYTHON})
else()
  set(GRIDRL_OPENDSS_PYTHON /usr/bin/python3)
endif()
# What tests/test_support.h needs, given to every test executable alike.
set(GRIDRL_TEST_DEFINITIONS
  GRIDRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GRIDRL_BINARY_DIR="${PROJECT_BINARY_DIR}"
  GRIDRL_OPENDSS_PYTHON="${GRIDRL_OPENDSS_PYTHON}")
add_executable(gridrl_tests ${GRIDRL_TEST_SOURCES})
target_compile_options(gridrl_tests PRIVATE ${GRIDRL_WARNINGS})
target_include_directories(gridrl_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(gridrl_tests PRIVATE ${GRIDRL_TEST_DEFINITIONS})
target_link_libraries(gridrl_tests PRIVATE gridrl_control gridrl_oracle gridrl_env gridrl_problem gridrl_report
                      gridrl_session gridrl_powerflow gridrl_dss gridrl_feeders gridrl_data
                      gridrl_model gridrl_common nlohmann_json::nlohmann_json
                      GTest::gtest GTest::gtest_main)
if(GRIDRL_WITH_TORCH)
  target_link_libraries(gridrl_tests PRIVATE gridrl_rl)
endif()
# The regulator pass's cache in the build tree: the tests share it (a test of the same feeder
# and data reads what an earlier one computed) and never touch the user's.
gtest_discover_tests(gridrl_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "GRIDRL_CACHE_DIR=${PROJECT_BINARY_DIR}/test-cache")
# Random feeders in time series against OpenDSS itself (tests/opendss/random_feeders.py): 30
# drawn cases, every node's voltage at every step; skips (status 3) without dss-python.
add_test(NAME OpenDSS.RandomFeedersInTimeSeriesMatchAtEveryStep
         COMMAND ${GRIDRL_OPENDSS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/opendss/random_feeders.py
                 --gridrl $<TARGET_FILE:gridrl> --cases 30 --seed 1)
set_tests_properties(OpenDSS.RandomFeedersInTimeSeriesMatchAtEveryStep PROPERTIES
                     SKIP_RETURN_CODE 3 TIMEOUT 1200
                     ENVIRONMENT "GRIDRL_CACHE_DIR=${PROJECT_BINARY_DIR}/test-cache")
# The distributed-training tests start `mpirun -np 2 gridrl train` (docs/distributed.md).
if(GRIDRL_MPI)
  target_compile_definitions(gridrl_tests PRIVATE GRIDRL_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

# The RL step allocates nothing (docs/benchmarks.md): proving it replaces the global operator new
# with a counting one, so the proof is an executable of its own and neither gridrl nor the other
# tests carry that replacement. Under the sanitizers it is built without the count (their
# allocator must see every allocation) and its tests skip.
add_executable(gridrl_alloc_tests alloc/step_allocations_test.cc alloc/counting_new.cc)
target_compile_options(gridrl_alloc_tests PRIVATE ${GRIDRL_WARNINGS})
target_include_directories(gridrl_alloc_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(gridrl_alloc_tests PRIVATE ${GRIDRL_TEST_DEFINITIONS}
  GRIDRL_COUNT_ALLOCATIONS=$<NOT:$<BOOL:${GRIDRL_SANITIZE}>>)
target_link_libraries(gridrl_alloc_tests PRIVATE gridrl_env gridrl_session gridrl_powerflow
                      gridrl_feeders gridrl_data gridrl_model gridrl_common
                      GTest::gtest GTest::gtest_main)
gtest_discover_tests(gridrl_alloc_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "GRIDRL_CACHE_DIR=${PROJECT_BINARY_DIR}/test-cache")

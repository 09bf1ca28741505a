find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB_RECURSE GRIDRL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
add_executable(gridrl_tests ${GRIDRL_TEST_SOURCES})
target_compile_options(gridrl_tests PRIVATE ${GRIDRL_WARNINGS})
target_include_directories(gridrl_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(gridrl_tests PRIVATE
  GRIDRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GRIDRL_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(gridrl_tests PRIVATE gridrl_rl gridrl_control gridrl_env gridrl_dss
                      gridrl_feeders
                      gridrl_data GTest::gtest GTest::gtest_main)
target_link_libraries(gridrl_tests PRIVATE gridrl_report)
if(TARGET gridrl_powerflow)
  target_link_libraries(gridrl_tests PRIVATE gridrl_powerflow)
endif()
gtest_discover_tests(gridrl_tests DISCOVERY_TIMEOUT 60)

cmake_minimum_required(VERSION 3.16)
project(gridrl VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GRIDRL_WERROR "Treat warnings as errors" ON)
option(GRIDRL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRIDRL_TESTS "Build the tests" ON)
option(GRIDRL_FUZZ "Build the libFuzzer target (needs clang)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

set(GRIDRL_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(GRIDRL_WERROR)
  list(APPEND GRIDRL_WARNINGS -Werror)
endif()
if(GRIDRL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# SuiteSparse KLU (Debian: libsuitesparse-dev).
find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(KLU_LIBRARY klu REQUIRED)
find_library(AMD_LIBRARY amd REQUIRED)
find_library(COLAMD_LIBRARY colamd REQUIRED)
find_library(BTF_LIBRARY btf REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 QUIET)
find_package(nlohmann_json 3 REQUIRED)

function(gridrl_module name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${name} PRIVATE ${GRIDRL_WARNINGS})
endfunction()

# Layering: common <- dss <- model <- powerflow <- app. Each module lists what it may use.
gridrl_module(gridrl_common src/common/strings.cc src/common/log.cc src/common/atomic_file.cc
              src/common/thread_pool.cc)
target_link_libraries(gridrl_common PUBLIC Threads::Threads)
gridrl_module(gridrl_model src/model/elements.cc)
target_link_libraries(gridrl_model PUBLIC gridrl_common)
gridrl_module(gridrl_dss src/dss/lexer.cc src/dss/interpreter.cc src/dss/properties_lines.cc
              src/dss/properties_transformer.cc src/dss/properties_other.cc)
target_link_libraries(gridrl_dss PUBLIC gridrl_model gridrl_common)
gridrl_module(gridrl_feeders src/feeders/builtin_feeder.cc)
gridrl_module(gridrl_data src/data/load_data.cc src/data/csv_table.cc src/data/q_synthesis.cc)
target_link_libraries(gridrl_data PUBLIC gridrl_common gridrl_feeders)

file(GLOB GRIDRL_POWERFLOW_SOURCES CONFIGURE_DEPENDS src/powerflow/*.cc)
if(GRIDRL_POWERFLOW_SOURCES)
  gridrl_module(gridrl_powerflow ${GRIDRL_POWERFLOW_SOURCES})
  target_include_directories(gridrl_powerflow PRIVATE ${KLU_INCLUDE_DIR})
  target_link_libraries(gridrl_powerflow PUBLIC gridrl_model gridrl_dss gridrl_common Eigen3::Eigen
                        PRIVATE ${KLU_LIBRARY} ${AMD_LIBRARY} ${COLAMD_LIBRARY} ${BTF_LIBRARY}
                        ${SUITESPARSECONFIG_LIBRARY})
endif()

# The control problem (env) and the baseline controllers (control).
gridrl_module(gridrl_env src/env/config.cc src/env/solar.cc src/env/agents.cc src/env/hourly_controls.cc src/env/pv_env.cc
              src/env/vector_env.cc)
target_link_libraries(gridrl_env PUBLIC gridrl_powerflow gridrl_data gridrl_feeders)
gridrl_module(gridrl_control src/control/curves.cc src/control/baselines.cc src/control/evaluate.cc)
target_link_libraries(gridrl_control PUBLIC gridrl_env)
# Figures with gnuplot (gridrl report).
gridrl_module(gridrl_report src/report/csv_readers.cc src/report/gnuplot.cc src/report/discover.cc
              src/report/sensitivity_figures.cc
              src/report/training_figure.cc src/report/evaluation_figures.cc
              src/report/feeder_map.cc src/report/run_settings.cc)
target_link_libraries(gridrl_report PUBLIC gridrl_powerflow gridrl_feeders gridrl_data
                      nlohmann_json::nlohmann_json)

# The learning (PPO in LibTorch). Only this module and the app link Torch; everything above
# builds without it. Torch's headers are SYSTEM includes so our -Werror does not see their
# warnings.
find_package(Torch REQUIRED PATHS /usr/lib/x86_64-linux-gnu/cmake/Torch)
gridrl_module(gridrl_rl src/rl/networks.cc src/rl/deadband_actor.cc src/rl/mlp_kernels.cc src/rl/ppo.cc
              src/rl/ppo_gradient.cc src/rl/rollout_buffer.cc src/rl/rollout_collector.cc
              src/rl/state_metrics.cc src/rl/neighbour_reward.cc src/rl/ppo_update.cc
              src/rl/checkpoint.cc src/rl/training_log.cc src/rl/trainer.cc
              src/rl/policy_controller.cc src/rl/settings.cc)
target_include_directories(gridrl_rl SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
target_link_libraries(gridrl_rl PUBLIC gridrl_control gridrl_env ${TORCH_LIBRARIES}
                      nlohmann_json::nlohmann_json Eigen3::Eigen)

file(GLOB GRIDRL_APP_SOURCES CONFIGURE_DEPENDS src/app/*.cc)
if(GRIDRL_APP_SOURCES)
  add_executable(gridrl ${GRIDRL_APP_SOURCES})
  target_compile_options(gridrl PRIVATE ${GRIDRL_WARNINGS})
  target_compile_definitions(gridrl PRIVATE GRIDRL_VERSION="${PROJECT_VERSION}")
  target_link_libraries(gridrl PRIVATE gridrl_rl gridrl_control gridrl_env gridrl_powerflow
                        gridrl_feeders gridrl_dss Threads::Threads nlohmann_json::nlohmann_json)
  target_link_libraries(gridrl PRIVATE gridrl_report)
  set_target_properties(gridrl PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endif()

if(GRIDRL_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(GRIDRL_FUZZ)
  add_subdirectory(fuzz)
endif()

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
option(GRIDRL_PYTHON "Build the Python module gridrl (pybind11, NumPy) into build/python" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

set(GRIDRL_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(GRIDRL_WERROR)
  list(APPEND GRIDRL_WARNINGS -Werror)
endif()
if(GRIDRL_SANITIZE)
  # -O1 (after the build type's flags, so it wins over Debug's -O0): the sanitizers catch the
  # same errors, and the sanitized test suite runs about twice as fast as at -O0. GCC 12's
  # maybe-uninitialized warns falsely inside std::regex at -O1 with the sanitizers; the Release
  # build keeps that warning.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
                      -O1 -Wno-maybe-uninitialized)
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

# Each module is a static library whose include root holds only its own headers (a link
# src/<dir> under build/include-roots/<dir>/, so sources keep writing "powerflow/solver.h").
# A module sees the headers of the modules it links: the PUBLIC ones when its own headers
# include theirs, PRIVATE otherwise. An include of a module it does not link (a lower layer
# reaching up: powerflow including "env/pv_env.h") is then "No such file" at build time.
function(gridrl_include_root target dir scope)
  set(root ${PROJECT_BINARY_DIR}/include-roots/${dir})
  file(MAKE_DIRECTORY ${root})
  if(NOT EXISTS ${root}/${dir})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/src/${dir} ${root}/${dir} SYMBOLIC)
  endif()
  target_include_directories(${target} ${scope} ${root})
endfunction()
function(gridrl_module name dir)
  add_library(${name} STATIC ${ARGN})
  gridrl_include_root(${name} ${dir} PUBLIC)
  target_compile_options(${name} PRIVATE ${GRIDRL_WARNINGS})
endfunction()

# The layers, lowest first: common; model; dss (the OpenDSS reader) and powerflow, which know
# nothing of each other; session (a script run with the power flow attached); feeders (the
# built-in feeder) and data (load profiles); env (the control problem); control (the IEEE 1547
# baselines and evaluation); oracle (the per-step optimum); problem (a problem's settings and
# their JSON); report (figures); rl (PPO, needs LibTorch); the gridrl executable on top.
gridrl_module(gridrl_common common src/common/strings.cc src/common/log.cc
              src/common/atomic_file.cc src/common/thread_pool.cc src/common/json_file.cc
              src/common/setting.cc src/common/suggest.cc
              src/common/digest.cc src/common/build_id.cc)
# xxHash (Debian libxxhash-dev) for the content digests of common/digest.h.
find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
find_library(XXHASH_LIBRARY xxhash REQUIRED)
target_include_directories(gridrl_common PRIVATE ${XXHASH_INCLUDE_DIR})
target_link_libraries(gridrl_common PUBLIC Threads::Threads nlohmann_json::nlohmann_json
                      PRIVATE ${XXHASH_LIBRARY})
# Distributed training (docs/distributed.md): the processes of a run, MPI's world when built
# with it and launched by mpirun or srun; without it gridrl runs in one process.
option(GRIDRL_MPI "Build MPI-distributed training (needs Open MPI: Debian libopenmpi-dev)" OFF)
gridrl_module(gridrl_dist dist src/dist/world.cc)
target_link_libraries(gridrl_dist PUBLIC gridrl_common)
if(GRIDRL_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_link_libraries(gridrl_dist PRIVATE MPI::MPI_CXX)
endif()
target_compile_definitions(gridrl_dist PRIVATE GRIDRL_MPI=$<BOOL:${GRIDRL_MPI}>)
gridrl_module(gridrl_model model src/model/elements.cc src/model/shapes.cc
              src/model/pv_output.cc)
target_link_libraries(gridrl_model PUBLIC gridrl_common)
gridrl_module(gridrl_dss dss src/dss/lexer.cc src/dss/interpreter.cc src/dss/properties_lines.cc
              src/dss/properties_transformer.cc src/dss/properties_other.cc
              src/dss/properties_curves.cc src/dss/properties_invcontrol.cc
              src/dss/time_units.cc)
target_link_libraries(gridrl_dss PUBLIC gridrl_model gridrl_common)
file(GLOB GRIDRL_POWERFLOW_SOURCES CONFIGURE_DEPENDS src/powerflow/*.cc)
gridrl_module(gridrl_powerflow powerflow ${GRIDRL_POWERFLOW_SOURCES})
target_include_directories(gridrl_powerflow PRIVATE ${KLU_INCLUDE_DIR})
target_link_libraries(gridrl_powerflow PUBLIC gridrl_model Eigen3::Eigen
                      PRIVATE gridrl_common ${KLU_LIBRARY} ${AMD_LIBRARY} ${COLAMD_LIBRARY}
                      ${BTF_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
gridrl_module(gridrl_feeders feeders src/feeders/builtin_feeder.cc)
target_link_libraries(gridrl_feeders PRIVATE gridrl_common)
gridrl_module(gridrl_session session src/session/session.cc src/session/feeder.cc)
target_link_libraries(gridrl_session PUBLIC gridrl_dss gridrl_powerflow
                      PRIVATE gridrl_common gridrl_feeders)
gridrl_module(gridrl_data data src/data/load_data.cc src/data/csv_table.cc
              src/data/q_synthesis.cc src/data/load_shapes.cc
              src/data/load_profiles.cc src/data/load_source.cc src/data/shape_export.cc)
target_link_libraries(gridrl_data PUBLIC gridrl_common gridrl_feeders gridrl_model)

gridrl_module(gridrl_env env src/env/config.cc src/env/agent_choice.cc src/env/solar.cc src/env/agents.cc
              src/env/hourly_controls.cc src/env/hourly_cache.cc src/env/feeder_loads.cc
              src/env/instance.cc
              src/env/pv_env.cc src/env/feeder_probe.cc src/env/vector_env.cc src/env/action_check.cc
              src/env/step_metrics.cc src/env/cloud_process.cc)
target_link_libraries(gridrl_env PUBLIC gridrl_session gridrl_powerflow gridrl_data
                      gridrl_model gridrl_common)
gridrl_module(gridrl_control control src/control/curves.cc src/control/baselines.cc
              src/control/stability.cc src/control/spectral_radius.cc src/control/evaluate.cc
              src/control/comparison.cc
              src/control/series_metrics.cc src/control/simulation.cc)
# Dense eigenvalues (stability edges, small loops' spectral radius): LAPACK's dgeev.
find_package(LAPACK REQUIRED)
target_link_libraries(gridrl_control PUBLIC gridrl_env PRIVATE gridrl_common ${LAPACK_LIBRARIES})
# GCC 12 warns falsely of a use after free inside Eigen's destructors as Spectra's
# UpperHessenbergEigen inlines them (-Wuse-after-free); only this file includes Spectra.
set_source_files_properties(src/control/spectral_radius.cc PROPERTIES COMPILE_OPTIONS
                            -Wno-use-after-free)
# The oracle (the per-step optimum, docs/oracle.md): linear programs with COIN-OR CLP.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)
gridrl_module(gridrl_oracle oracle src/oracle/linear_program.cc src/oracle/step_optimum.cc
              src/oracle/oracle_controller.cc)
target_link_libraries(gridrl_oracle PUBLIC gridrl_control gridrl_env PRIVATE gridrl_common
                      PkgConfig::CLP)
gridrl_module(gridrl_problem problem src/problem/problem.cc src/problem/evaluation_json.cc
              src/problem/simulation_json.cc src/problem/setting_differences.cc)
target_link_libraries(gridrl_problem PUBLIC gridrl_control gridrl_env gridrl_data gridrl_session
                      nlohmann_json::nlohmann_json PRIVATE gridrl_feeders gridrl_common)
# Figures with gnuplot (gridrl report).
gridrl_module(gridrl_report report src/report/csv_readers.cc src/report/gnuplot.cc
              src/report/discover.cc src/report/sensitivity_figures.cc
              src/report/training_figure.cc src/report/evaluation_figures.cc
              src/report/feeder_map.cc src/report/run_settings.cc
              src/report/simulation_figures.cc)
target_link_libraries(gridrl_report PUBLIC gridrl_session gridrl_model
                      PRIVATE gridrl_control gridrl_data gridrl_common nlohmann_json::nlohmann_json)

# The learning (PPO in LibTorch). Only this module and the commands that train or run a
# policy need Torch; with -DGRIDRL_WITH_TORCH=OFF everything else builds, and gridrl has no
# `train`, `bench train` or `policy:DIR`. Torch's headers are SYSTEM includes so our -Werror
# does not see their warnings.
option(GRIDRL_WITH_TORCH "Build the learning (needs LibTorch, Debian libtorch-dev)" ON)
if(GRIDRL_WITH_TORCH)
  find_package(Torch REQUIRED PATHS /usr/lib/x86_64-linux-gnu/cmake/Torch)
  gridrl_module(gridrl_rl rl src/rl/networks.cc src/rl/deadband_actor.cc src/rl/mlp_kernels.cc
                src/rl/ppo.cc src/rl/ppo_gradient.cc src/rl/sharded_step.cc
                src/rl/rollout_buffer.cc src/rl/rollout_collector.cc src/rl/rollout_gather.cc src/rl/neighbour_reward.cc
                src/rl/ppo_update.cc src/rl/checkpoint.cc src/rl/training_log.cc
                src/rl/trainer.cc src/rl/policy_controller.cc src/rl/settings.cc src/rl/resume.cc
                src/rl/policy_export.cc src/rl/policy_export_c.cc)
  target_include_directories(gridrl_rl SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
  target_link_libraries(gridrl_rl PUBLIC gridrl_control gridrl_env gridrl_problem
                        ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json
                        PRIVATE gridrl_common Eigen3::Eigen)
endif()

file(GLOB GRIDRL_APP_SOURCES CONFIGURE_DEPENDS src/app/*.cc)
if(NOT GRIDRL_WITH_TORCH)
  list(FILTER GRIDRL_APP_SOURCES EXCLUDE REGEX "cmd_(train|bench_train|export)\\.cc$")
endif()
add_executable(gridrl ${GRIDRL_APP_SOURCES})
gridrl_include_root(gridrl app PRIVATE)
target_compile_options(gridrl PRIVATE ${GRIDRL_WARNINGS})
target_compile_definitions(gridrl PRIVATE GRIDRL_VERSION="${PROJECT_VERSION}"
                           GRIDRL_WITH_TORCH=$<BOOL:${GRIDRL_WITH_TORCH}>)
target_link_libraries(gridrl PRIVATE gridrl_control gridrl_oracle gridrl_env gridrl_problem gridrl_report
                      gridrl_dist gridrl_session gridrl_powerflow gridrl_feeders gridrl_dss gridrl_data
                      gridrl_common Threads::Threads nlohmann_json::nlohmann_json)
if(GRIDRL_WITH_TORCH)
  target_link_libraries(gridrl PRIVATE gridrl_rl)
endif()
set_target_properties(gridrl PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

if(GRIDRL_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(GRIDRL_FUZZ)
  add_subdirectory(fuzz)
endif()

if(GRIDRL_PYTHON)
  add_subdirectory(python)
endif()

# libFuzzer target for the OpenDSS reader (not part of CI; see docs/fuzzing.md).
# Configure a separate build dir with clang:
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DGRIDRL_FUZZ=ON -DGRIDRL_TESTS=OFF
#   cmake --build build-fuzz --target fuzz_dss_reader
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GRIDRL_FUZZ needs clang (libFuzzer): CC=clang CXX=clang++")
endif()

set(GRIDRL_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
# The reader's libraries get coverage instrumentation; only the fuzz target links libFuzzer.
foreach(lib gridrl_common gridrl_model gridrl_dss)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${GRIDRL_FUZZ_SANITIZERS})
endforeach()

add_executable(fuzz_dss_reader fuzz_dss_reader.cc)
target_compile_options(fuzz_dss_reader PRIVATE ${GRIDRL_WARNINGS} -fsanitize=fuzzer
                       ${GRIDRL_FUZZ_SANITIZERS})
target_link_options(fuzz_dss_reader PRIVATE -fsanitize=fuzzer ${GRIDRL_FUZZ_SANITIZERS})
target_link_libraries(fuzz_dss_reader PRIVATE gridrl_dss)
set_target_properties(fuzz_dss_reader PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

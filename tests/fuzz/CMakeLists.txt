# The parser fuzzer (README "Tests"): mutation fuzzing of every input through the library's
# entry points, and the replay of its corpus of cases that once failed.
add_executable(vbic_fuzz_parsers fuzz_parsers.cpp case_runner.cpp mutator.cpp parser_families.cpp)
# vbic::scenario for the scenario file, which is read above every module whose names it holds.
target_link_libraries(vbic_fuzz_parsers PRIVATE vbic::io vbic::io_mesh vbic::planning vbic::geometry vbic::scenario)
vbic_set_warnings(vbic_fuzz_parsers)

# The corpus is fast (one child process per case) and runs with every test run.
add_test(NAME fuzz.corpus COMMAND vbic_fuzz_parsers replay --source ${PROJECT_SOURCE_DIR})
set_tests_properties(fuzz.corpus PROPERTIES LABELS corpus TIMEOUT 300)

# Fuzzing proper takes minutes: only with -DVBIC_FUZZ_TESTS=ON (`ctest -L fuzz`), and
# tools/fuzz.sh for long runs.
if(VBIC_FUZZ_TESTS)
  add_test(NAME fuzz.parsers COMMAND vbic_fuzz_parsers fuzz --source ${PROJECT_SOURCE_DIR} --cases 300 --seconds 30
                                     --seed 1 --save ${CMAKE_CURRENT_BINARY_DIR}/fuzz-failures)
  set_tests_properties(fuzz.parsers PROPERTIES LABELS fuzz TIMEOUT 1800)
endif()

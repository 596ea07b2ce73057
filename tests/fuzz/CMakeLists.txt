# Parser fuzz targets (docs/fuzzing.md): one per text format robosched reads. The targets are a
# library; with ROBOSCHED_FUZZ (clang) each becomes a libFuzzer executable fuzz_NAME, and in
# every test build the corpus replay test runs them on the committed corpus.
add_library(robosched_fuzz_targets STATIC
  targets.cpp
  scenario_yaml.cpp
  behavior_yaml.cpp
  demo_csv.cpp
  urdf.cpp
  protocol_line.cpp
  journal.cpp
)
target_include_directories(robosched_fuzz_targets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(robosched_fuzz_targets PRIVATE
  ROBOSCHED_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# targets.hpp needs no robosched header: the libraries stay PRIVATE.
target_link_libraries(robosched_fuzz_targets
  PRIVATE robosched::sim_executor robosched::planning robosched::drivers robosched_options)

# The seeded mutation loop: the same targets without libFuzzer, for a compiler without it (its
# generator is robosched::SplitMixRandom).
add_executable(robosched_fuzz_mutate mutation_driver.cpp)
target_link_libraries(robosched_fuzz_mutate
  PRIVATE robosched_fuzz_targets robosched::behaviors robosched_options)

if(ROBOSCHED_FUZZ)
  foreach(target_entry scenario:FuzzScenarioYaml behavior:FuzzBehaviorYaml demo_csv:FuzzDemoCsv
                       urdf:FuzzUrdf protocol:FuzzProtocolLine journal:FuzzJournal)
    string(REPLACE ":" ";" _pair ${target_entry})
    list(GET _pair 0 _name)
    list(GET _pair 1 _entry)
    add_executable(fuzz_${_name} libfuzzer_entry.cpp)
    target_compile_definitions(fuzz_${_name} PRIVATE ROBOSCHED_FUZZ_ENTRY=${_entry})
    target_link_libraries(fuzz_${_name} PRIVATE robosched_fuzz_targets robosched_options)
    target_link_options(fuzz_${_name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

if(ROBOSCHED_BUILD_TESTS)
  robosched_add_test(fuzz_corpus_replay_test
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/corpus_replay_test.cpp
    LIBS robosched_fuzz_targets)
endif()

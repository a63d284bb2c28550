# Fuzz targets: one TARGET_fuzz.cpp per target, its seeds in corpus/TARGET/.
# Always: fuzz_corpus_TARGET replays the seeds (ctest label `fuzz`).
# With EXO_FUZZ (clang): fuzz_TARGET is the libFuzzer program (scripts/fuzz.sh runs it).
set(exo_fuzz_targets tokenizer dispatcher protocol profile trace_reader)
set(exo_fuzz_libs_tokenizer exo_console)
set(exo_fuzz_libs_dispatcher exo_console)
set(exo_fuzz_libs_protocol exo_console)
set(exo_fuzz_libs_profile exo_config)
set(exo_fuzz_libs_trace_reader exo_offline)

foreach(target IN LISTS exo_fuzz_targets)
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/${target}_fuzz.cpp)
  add_executable(fuzz_corpus_${target} ${source} ${CMAKE_CURRENT_SOURCE_DIR}/corpus_main.cpp)
  target_link_libraries(fuzz_corpus_${target} PRIVATE ${exo_fuzz_libs_${target}})
  add_test(NAME fuzz_corpus_${target}
           COMMAND fuzz_corpus_${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  set_tests_properties(fuzz_corpus_${target} PROPERTIES LABELS fuzz TIMEOUT 300)
  if(EXO_FUZZ)
    add_executable(fuzz_${target} ${source})
    target_link_libraries(fuzz_${target} PRIVATE ${exo_fuzz_libs_${target}})
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()

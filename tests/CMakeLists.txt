include(GoogleTest)

# One test executable per test folder; the folder mirrors src/, runtime/ or commands/.
function(exo_test name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  cmake_parse_arguments(T "" "LABEL" "LIBS" ${ARGN})
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    EXO_SOURCE_DIR="${CMAKE_SOURCE_DIR}" EXO_BINARY_DIR="${CMAKE_BINARY_DIR}")
  set(labels unit)
  if(T_LABEL)
    set(labels ${T_LABEL})
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60)
endfunction()

if(EXO_TSAN)
  # The ThreadSanitizer build runs the two-thread tests of runtime/ only.
  exo_test(test_runtime runtime LIBS exo_runtime LABEL tsan)
  return()
endif()

exo_test(test_core      core      LIBS exo_core)
exo_test(test_config    config    LIBS exo_core)
exo_test(test_model     model     LIBS exo_core)
exo_test(test_algo      algo      LIBS exo_core)
exo_test(test_safety    safety    LIBS exo_core)
exo_test(test_telemetry telemetry LIBS exo_core nlohmann_json::nlohmann_json)
exo_test(test_devices   devices   LIBS exo_core exo_runtime)
exo_test(test_hal_sim   hal/sim   LIBS exo_core)
exo_test(test_offline   offline   LIBS exo_core nlohmann_json::nlohmann_json)
exo_test(test_runtime   runtime   LIBS exo_runtime LABEL "unit;tsan")
exo_test(test_commands  commands  LIBS exo_console nlohmann_json::nlohmann_json)
exo_test(test_e2e       e2e       LIBS exo_console nlohmann_json::nlohmann_json LABEL e2e)
if(TARGET test_e2e)
  add_dependencies(test_e2e exoctl)
endif()
# scripts/bench: the benchmark's parsers and statistics (never its timings).
if(TARGET exo_bench)
  exo_test(test_bench   bench     LIBS exo_bench)
endif()

# Fuzz targets; their corpora are replayed by the normal suite (label `fuzz`).
add_subdirectory(fuzz)

# Sanitizer builds: LeakSanitizer ignores the third-party leaks listed in test/sanitizers.
function(shoal_sanitizer_environment name)
  if(SHOAL_SANITIZE)
    set_property(TEST ${name} APPEND PROPERTY ENVIRONMENT
                 "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/test/sanitizers/lsan.supp")
  endif()
endfunction()

# Cross builds run what they built under qemu-user (cmake/toolchains/debian-cross.cmake). ctest
# prefixes a test's own executable with the emulator; a built program a test starts itself (the
# executable shoal-netns runs, the programs a shell test calls) takes SHOAL_TEST_EMULATOR, and
# shell tests read it as SHOAL_EMULATOR (empty in native builds).
set(SHOAL_TEST_EMULATOR "")
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  set(SHOAL_TEST_EMULATOR ${CMAKE_CROSSCOMPILING_EMULATOR})
endif()
string(REPLACE ";" " " SHOAL_EMULATOR_ENV "SHOAL_EMULATOR=${SHOAL_TEST_EMULATOR}")

# shoal_test(NAME SOURCES... LIBS ... [NETNS]): one GoogleTest executable, registered with ctest.
# Tests run from the source tree so config/ paths resolve; NETNS ones in a private network
# namespace (shoal-netns), for tests that use multicast.
function(shoal_test name)
  cmake_parse_arguments(T "NETNS" "" "LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/test-bin)
  target_compile_definitions(${name} PRIVATE SHOAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             SHOAL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(T_NETNS)
    # The target's name, not its file, so that a cross build's ctest runs shoal-netns emulated.
    add_test(NAME ${name} COMMAND shoal-netns ${SHOAL_TEST_EMULATOR} $<TARGET_FILE:${name}>
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  else()
    add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  endif()
  shoal_sanitizer_environment(${name})
  if(SHOAL_TEST_EMULATOR)
    # For the few checks qemu-user cannot give (a test skips them, saying why).
    set_property(TEST ${name} APPEND PROPERTY ENVIRONMENT "SHOAL_UNDER_EMULATION=1")
  endif()
  if(T_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

# shoal_netns_test(NAME COMMAND...): a multi-process test run in a private network namespace
# with multicast routed on loopback, so nothing leaves the machine and parallel runs are apart.
function(shoal_netns_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "COMMAND" ${ARGN})
  add_test(NAME ${name}
           COMMAND shoal-netns ${T_COMMAND}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES LABELS "multiprocess"
                       ENVIRONMENT "SHOAL_BIN=${PROJECT_BINARY_DIR}/bin;${SHOAL_EMULATOR_ENV}")
  shoal_sanitizer_environment(${name})
  if(T_TIMEOUT)
    set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT})
  endif()
endfunction()

# shoal_benchmark(NAME SOURCES... LIBS ...)
function(shoal_benchmark name)
  cmake_parse_arguments(B "" "" "LIBS" ${ARGN})
  add_executable(${name} ${B_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(${name} PRIVATE SHOAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

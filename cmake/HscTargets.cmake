# Helpers shared by every folder's CMakeLists.txt.

include_guard(GLOBAL)

# Compiler warnings for our own code. Generated and third-party code does not get them.
function(hsc_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(HSC_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(HSC_SANITIZE)
    # GCC 12's flow analysis sees sanitizer instrumentation as uninitialised reads (false
    # positives inside libstdc++'s <regex>/<functional>); the release build keeps the warning.
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
endfunction()

# Rooted includes: `#include "hsc/<folder>/x.hpp"` finds `<repo>/<folder>/x.hpp`.
# Each folder gets its own include root (a symlink in the build tree), so a target sees the
# headers of exactly the folders it links against, never the whole tree.
function(hsc_include_root target folder scope)
  set(root ${CMAKE_BINARY_DIR}/include/${folder})
  file(MAKE_DIRECTORY ${root}/hsc)
  if(NOT EXISTS ${root}/hsc/${folder})
    file(CREATE_LINK ${CMAKE_SOURCE_DIR}/${folder} ${root}/hsc/${folder} SYMBOLIC)
  endif()
  target_include_directories(${target} ${scope} ${root})
endfunction()

# Sanitizer defaults (tests/sanitizer/sanitizer_defaults.cpp) for an executable of the
# HSC_SANITIZE build; FAST_DDS for programs that run Fast DDS (see that file). No-op otherwise.
function(hsc_sanitizer_defaults target)
  cmake_parse_arguments(ARG "FAST_DDS" "" "" ${ARGN})
  if(HSC_SANITIZE)
    target_sources(${target} PRIVATE ${CMAKE_SOURCE_DIR}/tests/sanitizer/sanitizer_defaults.cpp)
    if(ARG_FAST_DDS)
      target_compile_definitions(${target} PRIVATE HSC_FAST_DDS_WORKAROUND)
    endif()
  endif()
endfunction()

# A GoogleTest executable whose cases CTest discovers one by one (each case runs in its own
# process, so tests that need a DDS domain take one per process).
#   hsc_add_gtest(NAME name LABEL label SOURCES a_test.cpp ... [LIBS ...] [TIMEOUT s]
#                 [NO_MAIN] [USES_FAST_DDS])
function(hsc_add_gtest)
  cmake_parse_arguments(ARG "NO_MAIN;USES_FAST_DDS" "NAME;LABEL;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} GTest::gtest)
  if(NOT ARG_NO_MAIN)
    target_link_libraries(${ARG_NAME} PRIVATE GTest::gtest_main)
  endif()
  hsc_target_warnings(${ARG_NAME})
  if(ARG_USES_FAST_DDS)
    hsc_sanitizer_defaults(${ARG_NAME} FAST_DDS)
  else()
    hsc_sanitizer_defaults(${ARG_NAME})
  endif()
  # Cases of a suite named `…Faults` (fault injection: kills, full disks, bad input) carry the
  # label `faults` too (`ctest -L faults`). gtest_discover_tests cannot give a test two labels
  # (its PROPERTIES lose the list), so the second label is set by a CTest include file read after
  # the discovered tests, over the list of that discovery's names.
  gtest_discover_tests(${ARG_NAME}
    DISCOVERY_MODE PRE_TEST
    DISCOVERY_TIMEOUT 60
    TEST_FILTER "-*Faults.*"
    PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT})
  gtest_discover_tests(${ARG_NAME}
    DISCOVERY_MODE PRE_TEST
    DISCOVERY_TIMEOUT 60
    TEST_FILTER "*Faults.*"
    TEST_LIST ${ARG_NAME}_FAULT_TESTS
    PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT})
  set(labels_file "${CMAKE_CURRENT_BINARY_DIR}/${ARG_NAME}_fault_labels.cmake")
  file(WRITE "${labels_file}"
    "foreach(test IN LISTS ${ARG_NAME}_FAULT_TESTS)\n"
    "  set_tests_properties(\"\${test}\" PROPERTIES LABELS \"${ARG_LABEL};faults\")\n"
    "endforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${labels_file}")
endfunction()

# GoogleTest from Debian's `googletest` sources, built for whatever the target is (host or cross),
# without our warning flags. Tests discover at test time so cross builds run discovery under qemu.
if(NOT TARGET GTest::gtest_main)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK ON CACHE BOOL "" FORCE)
  add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/_deps/googletest EXCLUDE_FROM_ALL SYSTEM)
endif()
include(GoogleTest)

# Per-test timeout (seconds): a hang under qemu must cost minutes, not ctest's default 1500 s.
set(EDGEGRASP_TEST_TIMEOUT 300 CACHE STRING "Timeout of one test in seconds")
set(EDGEGRASP_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/tests/data")

# edgegrasp_add_test(<name> SOURCES <src...> LIBS <lib...> [PREFIX <p>])
# PREFIX goes before every discovered test name ("calib." makes `ctest -R calib` select a part).
function(edgegrasp_add_test name)
  cmake_parse_arguments(ARG "" "PREFIX" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main GTest::gmock
                                        edgegrasp::warnings)
  target_compile_definitions(${name} PRIVATE
    EDGEGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    EDGEGRASP_TEST_DATA_DIR="${EDGEGRASP_TEST_DATA_DIR}")
  gtest_discover_tests(${name}
    TEST_PREFIX "${ARG_PREFIX}"
    DISCOVERY_MODE PRE_TEST
    DISCOVERY_TIMEOUT 120
    PROPERTIES TIMEOUT ${EDGEGRASP_TEST_TIMEOUT})
endfunction()

cmake_minimum_required(VERSION 3.25)
project(edgegrasp VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Edge-cloud grasp detection with a learned int8 codec")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Parts. The edge parts (protocol, hal, edge_fw) build for every target; the server needs LibTorch
# and OpenCV, which exist only for the host, so cross presets switch it off.
option(EDGEGRASP_DEVELOPER_MODE "Build tests, benchmarks and tools for developers" OFF)
option(EDGEGRASP_WERROR "Treat warnings in our code as errors" OFF)
option(EDGEGRASP_BUILD_SERVER "Build the decode-and-detect server (needs LibTorch, OpenCV)" ON)
option(EDGEGRASP_BUILD_FUZZERS "Build libFuzzer targets (clang only)" OFF)
option(EDGEGRASP_BUILD_BENCH "Build Google Benchmark targets (developer mode)" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(EdgegraspWarnings)
if(EDGEGRASP_DEVELOPER_MODE)
  enable_testing()
  include(EdgegraspTesting)
endif()
if(EDGEGRASP_BUILD_FUZZERS)
  include(EdgegraspFuzzing)
endif()

find_package(Threads REQUIRED)

add_subdirectory(protocol)
foreach(part IN ITEMS entropy hal edge_fw)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()
if(EDGEGRASP_BUILD_SERVER AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/server/CMakeLists.txt")
  add_subdirectory(server)
endif()

if(EDGEGRASP_DEVELOPER_MODE)
  add_subdirectory(tests)
  if(EDGEGRASP_BUILD_BENCH)
    add_subdirectory(bench)
  endif()
endif()
if(EDGEGRASP_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

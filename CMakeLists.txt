cmake_minimum_required(VERSION 3.25)
project(edgegrasp VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Edge-cloud grasp detection with a learned int8 codec")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Parts. The edge parts (protocol, entropy, hal, link, edge_fw) build for every target; the server needs LibTorch
# and OpenCV, which exist only for the host, so cross presets switch it off.
option(EDGEGRASP_DEVELOPER_MODE "Build tests, benchmarks and tools for developers" OFF)
option(EDGEGRASP_WERROR "Treat warnings in our code as errors" OFF)
option(EDGEGRASP_BUILD_SERVER "Build the decode-and-detect server (needs LibTorch, OpenCV)" ON)
option(EDGEGRASP_BUILD_FUZZERS "Build libFuzzer targets (clang only)" OFF)
option(EDGEGRASP_BUILD_BENCH "Build Google Benchmark targets (developer mode)" ON)
option(EDGEGRASP_BUILD_ROS "Build the ROS 1 node (ros/) where Debian's ROS 1 packages are found" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(EdgegraspWarnings)
include(EdgegraspAllocator)
if(EDGEGRASP_DEVELOPER_MODE)
  enable_testing()
  include(EdgegraspTesting)
endif()
if(EDGEGRASP_BUILD_FUZZERS)
  include(EdgegraspFuzzing)
endif()

find_package(Threads REQUIRED)

add_subdirectory(protocol)
# detect/ (the detector's backend-free C++ half) is built with the server, and serves the edge's
# LOCAL scheme where the edge build has OpenCV DNN (host builds; the cross sysroots have none).
foreach(part IN ITEMS entropy int8 sim hal tls link detect edge_fw)
  if(part STREQUAL "detect" AND NOT EDGEGRASP_BUILD_SERVER)
    continue()
  endif()
  add_subdirectory(${part})  # a missing part is a configure error, never a silent skip
endforeach()
if(EDGEGRASP_BUILD_SERVER)
  add_subdirectory(server)
  add_subdirectory(demo)
endif()
# The ROS node is optional by design (ros/ says so and returns when ROS is missing); host builds
# with the server only, after it, so its end-to-end test can start the real server.
if(EDGEGRASP_BUILD_ROS AND EDGEGRASP_BUILD_SERVER AND NOT EDGEGRASP_BUILD_FUZZERS)
  add_subdirectory(ros)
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

# install() rules and CPack (.deb for the server, the edge and the models): deploy/PACKAGING.md.
include(EdgegraspPackaging)

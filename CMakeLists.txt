cmake_minimum_required(VERSION 3.20)
project(headtrack VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(HEADTRACK_NATIVE "Tune for the build machine's CPU (-march=native)" OFF)
# x86-64-v2 (SSE4.2, POPCNT; every x86-64 CPU since about 2009) makes the profile popcounts one
# instruction each. Turn it off for older CPUs.
option(HEADTRACK_X86_64_V2 "Target x86-64-v2 on x86-64" ON)
if(HEADTRACK_NATIVE)
  add_compile_options(-march=native)
elseif(HEADTRACK_X86_64_V2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-march=x86-64-v2)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# Honour `#pragma omp simd` (vectorization hints only; no OpenMP runtime is used).
add_compile_options(-fopenmp-simd)

# Fuzzing (tests/fuzz, scripts/fuzz.sh): libFuzzer with ASan and UBSan, so clang only. Everything is
# instrumented for coverage, so give it a build directory of its own (scripts/fuzz.sh uses build-fuzz/).
option(HEADTRACK_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; instruments every target)" OFF)
if(HEADTRACK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HEADTRACK_FUZZ needs clang (configure with CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(absl REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)

# The service layers are optional so that the algorithm builds on a machine without gRPC.
option(HEADTRACK_BUILD_SERVICE "Build proto/, server/ and client/ (needs gRPC, Protobuf, prometheus-cpp)" ON)

enable_testing()

add_subdirectory(core)
if(HEADTRACK_BUILD_SERVICE)
  add_subdirectory(proto)
  add_subdirectory(server)
  add_subdirectory(client)
endif()
add_subdirectory(tools)
add_subdirectory(tests)

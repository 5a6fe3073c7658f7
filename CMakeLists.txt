cmake_minimum_required(VERSION 3.20)
project(motionedit VERSION 0.1.0 LANGUAGES CXX)

# One build for the whole project. Targets:
#   motionedit_motion   plain C++ motion representation and file formats (no LibTorch;
#                       the thin client links it)
#   motionedit_softdtw  Soft-DTW targets (plain C++, SIMD variants)
#   motionedit_data     synthetic edit dataset and dataset files (plain C++)
#   motionedit_model    the LibTorch model library (precompiled header)
#   motionedit_proto    generated messages and stubs of proto/ (server and client)
#   motionedit-server   the gRPC server;  motionedit-train  model-side tool;
#   motionedit          user-facing CLI
# MOTIONEDIT_FUZZ=ON (clang only) is a separate configuration that builds just
# the libFuzzer targets of fuzz/ and the torch-free libraries they need
# (scripts/fuzz drives it).
option(MOTIONEDIT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MOTIONEDIT_BUILD_BENCHES "Build benchmarks" ON)
option(MOTIONEDIT_WITH_TORCH "Build the LibTorch model library and tools" ON)
option(MOTIONEDIT_CUDA "Build the model against a CUDA LibTorch" OFF)
option(MOTIONEDIT_WITH_SERVER "Build the gRPC server (needs LibTorch, gRPC, prometheus-cpp)" ON)
set(MOTIONEDIT_SANITIZE OFF CACHE STRING "Sanitizers: OFF, ON/address (ASan + UBSan) or thread (TSan)")
option(MOTIONEDIT_FUZZ "Build only the libFuzzer targets of fuzz/ (needs clang; see scripts/fuzz)" OFF)
# MOTIONEDIT_MODEL_ONLY=ON builds model/ (the libraries, motionedit-train,
# engine_bench) and its own tests, without gRPC, protobuf, prometheus-cpp, the
# client or the server; Cairo is optional (without it training writes no loss
# plot). scripts/gpu_check uses it on a GPU machine that has PyTorch's LibTorch
# but not Debian's packages.
option(MOTIONEDIT_MODEL_ONLY "Build only model/ and its tests (scripts/gpu_check)" OFF)
if(MOTIONEDIT_MODEL_ONLY)
  set(MOTIONEDIT_WITH_SERVER OFF)
endif()
if(MOTIONEDIT_FUZZ)
  # No LibTorch, server, client, tests or benchmarks in this configuration.
  set(MOTIONEDIT_WITH_TORCH OFF)
  set(MOTIONEDIT_WITH_SERVER OFF)
  set(MOTIONEDIT_BUILD_TESTS OFF)
  set(MOTIONEDIT_BUILD_BENCHES OFF)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Debug CACHE STRING "Build type" FORCE)  # asserts on; fuzz/ adds -O1
  endif()
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  message(STATUS "Using ccache: ${CCACHE_PROGRAM}")
endif()

# MOTIONEDIT_SANITIZE: ON or "address" = ASan + UBSan; "thread" = TSan
# (scripts/sanitize builds the serving tests both ways).
if(MOTIONEDIT_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(MOTIONEDIT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_package(absl REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
if(MOTIONEDIT_MODEL_ONLY)
  pkg_check_modules(CAIRO IMPORTED_TARGET cairo)  # optional here: the training loss plot
else()
  pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)  # PNG plots (training curves, renders)
  # gRPC and protobuf: Debian ships pkg-config files, not CMake packages.
  pkg_check_modules(GRPCPP REQUIRED IMPORTED_TARGET grpc++)
  pkg_check_modules(PROTOBUF REQUIRED IMPORTED_TARGET protobuf)
endif()
if(MOTIONEDIT_WITH_SERVER)
  find_package(prometheus-cpp REQUIRED)
endif()
if(MOTIONEDIT_WITH_TORCH)
  # At the top level so that its imported targets are visible to every directory.
  find_package(Torch REQUIRED)
  if(MOTIONEDIT_CUDA AND NOT TORCH_CUDA_LIBRARIES)
    message(FATAL_ERROR "MOTIONEDIT_CUDA=ON needs a CUDA build of LibTorch: point CMAKE_PREFIX_PATH at it, e.g. "
                        "-DCMAKE_PREFIX_PATH=$(python3 -c 'import torch; print(torch.utils.cmake_prefix_path)')")
  endif()
endif()

include_directories(${PROJECT_SOURCE_DIR})
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

if(MOTIONEDIT_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()

if(MOTIONEDIT_MODEL_ONLY)
  add_subdirectory(model)
  if(MOTIONEDIT_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
  return()
endif()

add_subdirectory(proto)
add_subdirectory(model)
if(MOTIONEDIT_WITH_SERVER AND MOTIONEDIT_WITH_TORCH)
  add_subdirectory(server)
endif()
add_subdirectory(client)
include(cmake/install.cmake)

if(MOTIONEDIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(fuzz)  # FuzzShort: scripts/fuzz in its own build folder
endif()

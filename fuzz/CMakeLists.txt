# libFuzzer targets for the wire codec and the motion file readers.
#
# Two roles, by configuration:
#   normal build (MOTIONEDIT_FUZZ=OFF): only the ctest hook FuzzShort, which runs
#     `scripts/fuzz 15` in its own build folder (below this directory's binary
#     folder) with clang; skipped (exit 77) where no clang with libFuzzer exists.
#   fuzz build (MOTIONEDIT_FUZZ=ON, clang): the torch-free motion library, the
#     generated messages plus the codec (no gRPC), the fuzz_* targets and the seed
#     generator, all with -fsanitize=fuzzer-no-link,address,undefined.
if(NOT MOTIONEDIT_FUZZ)
  add_test(NAME FuzzShort COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/fuzz 15)
  set_tests_properties(FuzzShort PROPERTIES
    ENVIRONMENT "FUZZ_BUILD_DIR=${CMAKE_CURRENT_BINARY_DIR}/build;CMAKE=${CMAKE_COMMAND}"
    SKIP_RETURN_CODE 77
    LABELS fuzz  # scripts/test -LE fuzz leaves it out
    TIMEOUT 900)
  return()
endif()

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MOTIONEDIT_FUZZ=ON needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

# Everything below (the libraries too) is instrumented for coverage and checked
# by ASan and UBSan; UB aborts, so that libFuzzer reports it as a crash.
add_compile_options(-O1 -g -fno-omit-frame-pointer
  -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
add_link_options(-fsanitize=address,undefined)

# The motion library (model/motion); the rest of model/ is defined but not built.
add_subdirectory(${PROJECT_SOURCE_DIR}/model ${PROJECT_BINARY_DIR}/model EXCLUDE_FROM_ALL)

# The v1 messages (protoc --cpp_out only: no gRPC stubs) and the wire codec.
find_program(PROTOC protoc REQUIRED)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(proto ${PROJECT_SOURCE_DIR}/proto/motionedit/v1/motionedit.proto)
add_custom_command(
  OUTPUT ${gen}/motionedit/v1/motionedit.pb.cc ${gen}/motionedit/v1/motionedit.pb.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
  COMMAND ${PROTOC} --proto_path=${PROJECT_SOURCE_DIR}/proto --cpp_out=${gen} ${proto}
  DEPENDS ${proto}
  COMMENT "protoc (messages only) motionedit/v1/motionedit.proto")
add_library(fuzz_wire STATIC ${gen}/motionedit/v1/motionedit.pb.cc ${PROJECT_SOURCE_DIR}/proto/codec/motion_codec.cc)
target_include_directories(fuzz_wire PUBLIC ${gen})
target_link_libraries(fuzz_wire PUBLIC motionedit_motion PkgConfig::PROTOBUF absl::statusor
  PRIVATE absl::str_format)

# One executable per target: fuzz_<name> from fuzz_<name>.cc.
# The server's request edge (server/convert.cc; torch- and gRPC-free) for fuzz_request.
add_library(fuzz_edge STATIC ${PROJECT_SOURCE_DIR}/server/convert.cc)
target_link_libraries(fuzz_edge PUBLIC fuzz_wire motionedit_engine_api motionedit_motion absl::str_format)

set(MOTIONEDIT_FUZZ_TARGETS npy npz safetensors amass_npz bvh motion_file codec request)
foreach(t ${MOTIONEDIT_FUZZ_TARGETS})
  add_executable(fuzz_${t} fuzz_${t}.cc)
  target_link_libraries(fuzz_${t} PRIVATE motionedit_motion)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_codec PRIVATE fuzz_wire)
target_link_libraries(fuzz_request PRIVATE fuzz_edge)

# The seed generator (scripts/fuzz): small valid inputs per target, from the
# repository's sample motions. A plain program (no libFuzzer main).
add_executable(fuzz_make_seeds make_seeds.cc)
target_link_libraries(fuzz_make_seeds PRIVATE fuzz_wire motionedit_motion)

# motionedit_proto: the generated C++ messages and gRPC stubs of
# proto/motionedit/v1/*.proto, plus grpc.health.v1 and the reflection protos
# for the tests' clients. The server and the client both link it.
find_program(PROTOC protoc REQUIRED)
find_program(GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)

set(MOTIONEDIT_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${MOTIONEDIT_PROTO_OUT})

# motionedit_generate_proto(ROOT FILE): FILE relative to the include root ROOT.
function(motionedit_generate_proto root file out_srcs)
  get_filename_component(stem ${file} NAME_WE)
  get_filename_component(dir ${file} DIRECTORY)
  set(base ${MOTIONEDIT_PROTO_OUT}/${dir}/${stem})
  set(outs ${base}.pb.cc ${base}.pb.h ${base}.grpc.pb.cc ${base}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND ${PROTOC} --proto_path=${root} --cpp_out=${MOTIONEDIT_PROTO_OUT} --grpc_out=${MOTIONEDIT_PROTO_OUT}
            --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN} ${root}/${file}
    DEPENDS ${root}/${file}
    COMMENT "protoc ${file}")
  set(${out_srcs} ${${out_srcs}} ${base}.pb.cc ${base}.grpc.pb.cc PARENT_SCOPE)
endfunction()

set(srcs)
motionedit_generate_proto(${CMAKE_CURRENT_SOURCE_DIR} motionedit/v1/motionedit.proto srcs)
add_library(motionedit_proto STATIC ${srcs})
target_include_directories(motionedit_proto PUBLIC $<BUILD_INTERFACE:${MOTIONEDIT_PROTO_OUT}> $<INSTALL_INTERFACE:include>)
target_link_libraries(motionedit_proto PUBLIC PkgConfig::GRPCPP PkgConfig::PROTOBUF)
set_target_properties(motionedit_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Standard protos for clients: health checking (the client library), reflection (tests).
set(test_srcs)
set(GRPC_PROTO_ROOT /usr/share/grpc-proto)
motionedit_generate_proto(${GRPC_PROTO_ROOT} grpc/health/v1/health.proto test_srcs)
motionedit_generate_proto(${GRPC_PROTO_ROOT} grpc/reflection/v1alpha/reflection.proto test_srcs)
add_library(motionedit_std_protos STATIC ${test_srcs})
target_include_directories(motionedit_std_protos PUBLIC $<BUILD_INTERFACE:${MOTIONEDIT_PROTO_OUT}> $<INSTALL_INTERFACE:include>)
target_link_libraries(motionedit_std_protos PUBLIC PkgConfig::GRPCPP PkgConfig::PROTOBUF)

# motionedit_codec: the one wire codec (motion library <-> v1::Motion) that the
# server and the client both link (codec/motion_codec.h).
add_library(motionedit_codec STATIC codec/motion_codec.cc)
target_link_libraries(motionedit_codec PUBLIC motionedit_motion motionedit_proto absl::statusor
  PRIVATE absl::str_format)
target_include_directories(motionedit_codec PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
set_target_properties(motionedit_codec PROPERTIES POSITION_INDEPENDENT_CODE ON)

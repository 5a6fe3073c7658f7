# The Python client package `motionedit` (docs/python.md), assembled in
# build/python/: the sources of client/python/motionedit/ plus the stubs that
# Debian's protoc and grpc_python_plugin generate from proto/ and from
# grpc-proto's health.proto. Use it with PYTHONPATH=build/python on Debian's
# python3 (python3-grpcio, python3-protobuf, python3-numpy).
find_program(GRPC_PYTHON_PLUGIN grpc_python_plugin)
find_program(MOTIONEDIT_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT GRPC_PYTHON_PLUGIN OR NOT MOTIONEDIT_PYTHON)
  message(STATUS "Python client: grpc_python_plugin or /usr/bin/python3 not found, not built")
  return()
endif()

set(PY_OUT ${PROJECT_BINARY_DIR}/python)
set(PY_PKG ${PY_OUT}/motionedit)
file(GLOB_RECURSE py_sources CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/motionedit
  ${CMAKE_CURRENT_SOURCE_DIR}/motionedit/*.py)
set(py_outputs)
foreach(f ${py_sources})
  add_custom_command(OUTPUT ${PY_PKG}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/motionedit/${f} ${PY_PKG}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/motionedit/${f})
  list(APPEND py_outputs ${PY_PKG}/${f})
endforeach()

# The service's stubs: proto/motionedit/v1/motionedit.proto -> motionedit/v1/motionedit_pb2*.py,
# so the generated `from motionedit.v1 import motionedit_pb2` lands inside the package.
set(stubs ${PY_PKG}/v1/motionedit_pb2.py ${PY_PKG}/v1/motionedit_pb2_grpc.py)
add_custom_command(OUTPUT ${stubs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PY_PKG}/v1
  COMMAND ${PROTOC} --proto_path=${PROJECT_SOURCE_DIR}/proto --python_out=${PY_OUT} --grpc_python_out=${PY_OUT}
          --plugin=protoc-gen-grpc_python=${GRPC_PYTHON_PLUGIN} motionedit/v1/motionedit.proto
  DEPENDS ${PROJECT_SOURCE_DIR}/proto/motionedit/v1/motionedit.proto
  COMMENT "protoc (Python) motionedit.proto")
# grpc.health.v1, copied under motionedit/_health/ so the stubs do not shadow
# the `grpc` package (the service name on the wire stays grpc.health.v1.Health).
set(health_src ${PY_OUT}/proto_src/motionedit/_health/health.proto)
set(health_stubs ${PY_PKG}/_health/health_pb2.py ${PY_PKG}/_health/health_pb2_grpc.py)
add_custom_command(OUTPUT ${health_stubs}
  COMMAND ${CMAKE_COMMAND} -E copy /usr/share/grpc-proto/grpc/health/v1/health.proto ${health_src}
  COMMAND ${PROTOC} --proto_path=${PY_OUT}/proto_src --python_out=${PY_OUT} --grpc_python_out=${PY_OUT}
          --plugin=protoc-gen-grpc_python=${GRPC_PYTHON_PLUGIN} motionedit/_health/health.proto
  DEPENDS /usr/share/grpc-proto/grpc/health/v1/health.proto
  COMMENT "protoc (Python) health.proto")
# Our default skeleton, for retargeting other rigs' BVH on the client.
set(skeleton_json ${PY_PKG}/default_skeleton.json)
add_custom_command(OUTPUT ${skeleton_json}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${PROJECT_SOURCE_DIR}/assets/skeleton/default.json ${skeleton_json}
  DEPENDS ${PROJECT_SOURCE_DIR}/assets/skeleton/default.json)
add_custom_target(motionedit_python ALL DEPENDS ${py_outputs} ${stubs} ${health_stubs} ${skeleton_json})
set(MOTIONEDIT_PYTHON_PATH ${PY_OUT} CACHE INTERNAL "")

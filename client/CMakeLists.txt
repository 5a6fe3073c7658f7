# The client library and the user-facing CLI `motionedit`. Neither links
# LibTorch: the plain motion library, gRPC, and for `render` Cairo and giflib.

# The client library: motion files in and out (through the wire codec,
# proto/codec) and a gRPC client of the motionedit API.
add_library(motionedit_client
  backoff.cc
  client.cc
  motion_proto.cc
)
target_link_libraries(motionedit_client PUBLIC
  motionedit_motion motionedit_codec motionedit_proto motionedit_std_protos absl::statusor absl::str_format)

# giflib (`motionedit render` GIFs): Debian ships neither a pkg-config file nor
# a CMake package for it.
find_path(GIF_INCLUDE_DIR gif_lib.h REQUIRED)
find_library(GIF_LIBRARY NAMES gif REQUIRED)
if(NOT TARGET giflib::giflib)
  add_library(giflib::giflib UNKNOWN IMPORTED GLOBAL)
  set_target_properties(giflib::giflib PROPERTIES
    IMPORTED_LOCATION "${GIF_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${GIF_INCLUDE_DIR}")
endif()

add_executable(motionedit
  cli/main.cc
  cli/batch_edit.cc
  cli/bench_command.cc
  cli/cli_common.cc
  cli/cli_flags.cc
  cli/connection.cc
  cli/convert_command.cc
  cli/edit_command.cc
  cli/remote_info_commands.cc
  cli/render_command.cc
  cli/motion_render.cc
  cli/stick_figure.cc
  cli/gif_writer.cc
)
target_link_libraries(motionedit PRIVATE motionedit_client motionedit_motion motionedit_tools_util
  nlohmann_json::nlohmann_json PkgConfig::CAIRO giflib::giflib
  absl::flags absl::flags_parse absl::flags_reflection absl::strings absl::str_format absl::status absl::statusor)
set_target_properties(motionedit PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The Python client package (build/python/motionedit).
add_subdirectory(python)

# The user-facing CLI `motionedit`. Links the plain motion library, Cairo and
# giflib only (no LibTorch).

# giflib: Debian ships neither a pkg-config file nor a CMake package for it.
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
  cli/cli_common.cc
  cli/convert_command.cc
  cli/render_command.cc
  cli/motion_render.cc
  cli/stick_figure.cc
  cli/gif_writer.cc
)
target_link_libraries(motionedit PRIVATE motionedit_motion PkgConfig::CAIRO giflib::giflib
  absl::flags absl::flags_parse absl::strings absl::str_format absl::status absl::statusor)
set_target_properties(motionedit PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# cli_test (tests/) decodes the PNGs and GIFs that `motionedit render` writes.
# tests/ is configured after this directory, so the libraries are added once
# the top-level directory is done.
function(motionedit_link_cli_test_decoders)
  if(TARGET cli_test)
    target_link_libraries(cli_test PRIVATE PkgConfig::CAIRO giflib::giflib)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL motionedit_link_cli_test_decoders)

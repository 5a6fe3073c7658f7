# The user-facing CLI `motionedit`. Links the plain motion library only (no LibTorch).
add_executable(motionedit
  cli/main.cc
  cli/cli_common.cc
  cli/convert_command.cc
)
target_link_libraries(motionedit PRIVATE motionedit_motion absl::flags absl::flags_parse absl::strings)
set_target_properties(motionedit PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_library(motionedit_tools_util STATIC progress_bar.cc)
target_link_libraries(motionedit_tools_util PUBLIC absl::str_format)

add_executable(motionedit-train train_main.cc data_command.cc)
target_link_libraries(motionedit-train PRIVATE motionedit_data motionedit_tools_util
  absl::flags absl::flags_parse absl::flags_usage nlohmann_json::nlohmann_json)

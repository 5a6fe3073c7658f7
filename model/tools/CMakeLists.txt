add_library(motionedit_tools_util STATIC progress_bar.cc)
target_link_libraries(motionedit_tools_util PUBLIC absl::str_format)

add_executable(motionedit-train train_main.cc data_command.cc)
target_link_libraries(motionedit-train PRIVATE motionedit_data motionedit_tools_util
  absl::flags absl::flags_parse absl::flags_usage nlohmann_json::nlohmann_json)
if(MOTIONEDIT_WITH_TORCH)
  target_sources(motionedit-train PRIVATE train_command.cc text_command.cc eval_command.cc probe_command.cc)
  target_link_libraries(motionedit-train PRIVATE motionedit_model absl::str_format)
  target_compile_definitions(motionedit-train PRIVATE MOTIONEDIT_WITH_TORCH=1)
endif()

if(MOTIONEDIT_WITH_TORCH AND MOTIONEDIT_BUILD_BENCHES)
  add_executable(engine_bench engine_bench.cc)
  target_link_libraries(engine_bench PRIVATE motionedit_model nlohmann_json::nlohmann_json absl::strings absl::flags
    absl::flags_parse absl::flags_usage)
  target_precompile_headers(engine_bench REUSE_FROM motionedit_model)
endif()

# Synthetic edit dataset, ground truth and dataset files (plain C++, no LibTorch).
add_library(motionedit_data STATIC
  body_pose.cc
  actions.cc
  edits.cc
  ground_truth.cc
  synth.cc
  dataset.cc
  stats.cc
  source_distance.cc
  retime_source.cc
  sources.cc
  free_gesture.cc
  source_maker.cc
  ops/posed.cc
  ops/foot_lock.cc
  ops/loop_extend.cc
  ops/ops_common.cc
  ops/edit_operator.cc
  ops/arm_ops.cc
  ops/tempo_ops.cc
  ops/leg_ops.cc
  ops/trunk_ops.cc
)
target_link_libraries(motionedit_data
  PUBLIC motionedit_motion motionedit_softdtw absl::status absl::statusor
  PRIVATE nlohmann_json::nlohmann_json absl::strings absl::str_format Threads::Threads)
set_target_properties(motionedit_data PROPERTIES POSITION_INDEPENDENT_CODE ON)

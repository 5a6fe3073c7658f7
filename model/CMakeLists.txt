file(READ ${PROJECT_SOURCE_DIR}/assets/skeleton/default.json MOTIONEDIT_DEFAULT_SKELETON_JSON)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/assets/skeleton/default.json)
configure_file(motion/default_skeleton_json.h.in
  ${PROJECT_BINARY_DIR}/generated/model/motion/default_skeleton_json.h @ONLY)

# --- General file formats (no LibTorch, nothing of motions): .npy, .npz,
# safetensors, atomic files and directories. ---
add_library(motionedit_io STATIC
  io/npy.cc
  io/npz.cc
  io/safetensors.cc
  io/atomic_dir.cc
)
target_link_libraries(motionedit_io
  PUBLIC absl::status absl::statusor absl::strings absl::str_format
  PRIVATE PkgConfig::LIBZIP nlohmann_json::nlohmann_json)
set_target_properties(motionedit_io PROPERTIES POSITION_INDEPENDENT_CODE ON)

# --- Plain C++ motion library (no LibTorch): representation and motion file formats. ---
add_library(motionedit_motion STATIC
  motion/rotation.cc
  motion/skeleton.cc
  motion/motion.cc
  motion/kinematics.cc
  motion/features.cc
  motion/floor_contact.cc
  motion/resample.cc
  motion/amass_npz.cc
  motion/bvh.cc
  motion/bvh_tokens.cc
  motion/bvh_rig.cc
  motion/retarget.cc
  motion/motion_file.cc
)
target_link_libraries(motionedit_motion
  PUBLIC motionedit_io absl::status absl::statusor absl::strings absl::str_format
  PRIVATE PkgConfig::LIBZIP nlohmann_json::nlohmann_json)
target_include_directories(motionedit_motion PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:include>)
set_target_properties(motionedit_motion PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_subdirectory(softdtw)
add_subdirectory(data)

# --- The engine's torch-free seam: request limits and their validator, the
# sampler registry (the server's scheduler and edge compile against these and
# engine/edit_engine.h without LibTorch headers). ---
set(MOTIONEDIT_ENGINE_API_SOURCES engine/limits.cc engine/errors.cc diffusion/sampler_names.cc)
add_library(motionedit_engine_api STATIC ${MOTIONEDIT_ENGINE_API_SOURCES})
target_link_libraries(motionedit_engine_api
  PUBLIC motionedit_data absl::status absl::statusor
  PRIVATE absl::strings absl::str_format)

# --- The LibTorch model library (precompiled header; few torch translation units). ---
if(MOTIONEDIT_WITH_TORCH)
  # One folder per concept; every .cc of these folders belongs to the library.
  file(GLOB MOTIONEDIT_MODEL_SOURCES CONFIGURE_DEPENDS
    data/tensor_batch.cc layers/*.cc text/*.cc nn/*.cc diffusion/*.cc engine/*.cc train/*.cc eval/*.cc)
  list(TRANSFORM MOTIONEDIT_ENGINE_API_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE api_sources)
  list(REMOVE_ITEM MOTIONEDIT_MODEL_SOURCES ${api_sources})
  add_library(motionedit_model STATIC ${MOTIONEDIT_MODEL_SOURCES})
  target_link_libraries(motionedit_model
    PUBLIC motionedit_engine_api motionedit_data ${TORCH_LIBRARIES} absl::status absl::statusor
    PRIVATE nlohmann_json::nlohmann_json absl::strings absl::str_format absl::synchronization)
  if(TARGET PkgConfig::CAIRO)
    target_link_libraries(motionedit_model PRIVATE PkgConfig::CAIRO)
  else()  # MOTIONEDIT_MODEL_ONLY without Cairo: PlotCurves reports that it cannot draw
    target_compile_definitions(motionedit_model PRIVATE MOTIONEDIT_NO_CAIRO=1)
  endif()
  # Test and tool targets that use LibTorch reuse this PCH (REUSE_FROM); the
  # library is not position-independent so that executables can share it.
  target_precompile_headers(motionedit_model PRIVATE torch_pch.h)
endif()

add_subdirectory(tools)

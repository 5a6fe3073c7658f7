find_package(GTest REQUIRED)
include(GoogleTest)

# motionedit_test(NAME LIBS...): one gtest binary per module, from NAME.cc
# (plus any NAME_*.cc beside it), registered with ctest.
function(motionedit_test name)
  file(GLOB extra CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}_*.cc)
  add_executable(${name} ${name}.cc ${extra} test_util.cc)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    MOTIONEDIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MOTIONEDIT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
endfunction()

motionedit_test(motion_test motionedit_motion)
motionedit_test(formats_test motionedit_motion)
motionedit_test(softdtw_test motionedit_softdtw)
motionedit_test(progress_bar_test motionedit_tools_util)
motionedit_test(data_test motionedit_data)
add_dependencies(data_test motionedit-train)
target_link_libraries(data_test PRIVATE nlohmann_json::nlohmann_json)

# LibTorch tests: one binary per model module, reusing the library's PCH.
function(motionedit_torch_test name)
  motionedit_test(${name} motionedit_model ${ARGN})
  target_precompile_headers(${name} REUSE_FROM motionedit_model)
endfunction()
if(MOTIONEDIT_WITH_TORCH)
  motionedit_torch_test(model_data_test)
  foreach(t text_test nn_test diffusion_test engine_test train_test eval_test)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.cc)
      motionedit_torch_test(${t})
    endif()
  endforeach()
  if(TARGET eval_test)
    add_dependencies(eval_test motionedit-train)  # `motionedit-train eval`
    target_sources(eval_test PRIVATE tiny_checkpoint.cc)
  endif()
  if(TARGET motionedit-server)
    # End to end: the real server binary on loopback ports, driven by gRPC stubs.
    motionedit_torch_test(server_test)
    target_sources(server_test PRIVATE tiny_checkpoint.cc)
    target_link_libraries(server_test PRIVATE motionedit_client motionedit_proto motionedit_std_protos)
    add_dependencies(server_test motionedit-server motionedit)
  endif()
  if(TARGET motionedit_server)
    # The scheduler, job and edge without a model: a scripted fake engine
    # (fake_engine.h), no LibTorch headers, no sleeps.
    motionedit_test(serving_test motionedit_server)
  endif()
  if(TARGET train_test)
    add_dependencies(train_test motionedit-train)  # the kill-and-resume test runs the tool
  endif()
endif()
if(MOTIONEDIT_MODEL_ONLY)
  return()  # scripts/gpu_check: the model's tests only (no CLI, server, client or deployment)
endif()
motionedit_test(cli_test motionedit_motion)
target_link_libraries(cli_test PRIVATE PkgConfig::CAIRO giflib::giflib)  # decodes what `render` writes
add_dependencies(cli_test motionedit)

# The installed client SDK works from another CMake project (find_package).
add_test(NAME FindPackageConsumer
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/find_package_consumer
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/find_package_consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/find_package_consumer/run.cmake)
set_tests_properties(FindPackageConsumer PROPERTIES TIMEOUT 600)

# Deployment files (Dockerfile, deploy/): yamllint, promtool, dashboard and metric
# names, the Dockerfile's package list; kustomize renders (skipped without kubectl).
add_test(NAME DeployChecks COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy_checks.sh static)
add_test(NAME DeployKustomize COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy_checks.sh kustomize)
set_tests_properties(DeployChecks DeployKustomize PROPERTIES TIMEOUT 120)
set_tests_properties(DeployKustomize PROPERTIES SKIP_RETURN_CODE 77)
# The bundled model's recipe (scripts/make_model) is one consistent chain.
add_test(NAME MakeModelRecipe COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/make_model_check.sh)
set_tests_properties(MakeModelRecipe PROPERTIES TIMEOUT 60)
# The side-swap test's dataset copy (scripts/swap_sides.py).
add_test(NAME SwapSidesScript COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/swap_sides_check.sh $<TARGET_FILE:motionedit-train>)
set_tests_properties(SwapSidesScript PROPERTIES TIMEOUT 120)
# The side-pair report of an evaluation (scripts/side_pair_report.py).
add_test(NAME SidePairReportScript COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/side_pair_report_check.sh)

# The Python client (client/python) against a real server with the bundled model.
if(TARGET motionedit_python AND TARGET motionedit-server)
  add_test(NAME PythonClient
    COMMAND ${MOTIONEDIT_PYTHON} -m unittest -v test_client
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/client/python/tests)
  set_tests_properties(PythonClient PROPERTIES TIMEOUT 300 ENVIRONMENT
    "PYTHONPATH=${MOTIONEDIT_PYTHON_PATH};PYTHONDONTWRITEBYTECODE=1;OMP_NUM_THREADS=1;MOTIONEDIT_SERVER=${PROJECT_BINARY_DIR}/bin/motionedit-server;MOTIONEDIT_CLI=${PROJECT_BINARY_DIR}/bin/motionedit;MOTIONEDIT_MODEL=${PROJECT_SOURCE_DIR}/assets/models/default;MOTIONEDIT_SAMPLES=${PROJECT_SOURCE_DIR}/assets/samples")
endif()
if(TARGET motionedit_python)
  add_test(NAME PythonPackage COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_package_check.sh
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/python_package)
  set_tests_properties(PythonPackage PROPERTIES TIMEOUT 120)
endif()

# The Blender add-on (client/blender) in headless Blender (Debian's, from scripts/setup).
find_program(BLENDER blender)
if(BLENDER AND TARGET motionedit_python AND TARGET motionedit-server)
  add_test(NAME BlenderAddon
    COMMAND ${BLENDER} -b --factory-startup --python-exit-code 1 --python ${PROJECT_SOURCE_DIR}/client/blender/tests/test_addon.py
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/client/blender/tests)
  set_tests_properties(BlenderAddon PROPERTIES TIMEOUT 300 ENVIRONMENT
    "MOTIONEDIT_PYTHONPATH=${MOTIONEDIT_PYTHON_PATH};PYTHONDONTWRITEBYTECODE=1;OMP_NUM_THREADS=1;MOTIONEDIT_SERVER=${PROJECT_BINARY_DIR}/bin/motionedit-server;MOTIONEDIT_CLI=${PROJECT_BINARY_DIR}/bin/motionedit;MOTIONEDIT_MODEL=${PROJECT_SOURCE_DIR}/assets/models/default;MOTIONEDIT_SAMPLES=${PROJECT_SOURCE_DIR}/assets/samples")
elseif(NOT BLENDER)
  message(STATUS "Blender not found: the BlenderAddon test is not registered (scripts/setup installs it)")
endif()

# motionedit_server: the gRPC service, scheduler, job, metrics and config. No
# LibTorch: it reaches the engine through model/engine/edit_engine.h (the
# torch-free engine API) and the wire through proto/codec.
# motionedit-server: its main, the one place that links the LibTorch engine
# (model/engine/engine_factory.h).
add_library(motionedit_server STATIC batching.cc config.cc convert.cc fair_queue.cc job.cc log.cc metrics.cc scheduler.cc service.cc token_auth.cc)
target_link_libraries(motionedit_server PUBLIC motionedit_engine_api motionedit_codec motionedit_proto prometheus-cpp::pull
  nlohmann_json::nlohmann_json
  absl::flags absl::strings absl::str_format absl::time absl::status absl::statusor)
target_compile_definitions(motionedit_server PRIVATE
  MOTIONEDIT_DEFAULT_MODEL_DIR="${PROJECT_SOURCE_DIR}/assets/models/default")

add_executable(motionedit-server main.cc thread_stack.cc)
# thread_stack.cc interposes pthread_attr_setstacksize for civetweb (the metrics
# exposer): export it from the executable so that shared libraries bind to it.
target_link_options(motionedit-server PRIVATE -Wl,--export-dynamic-symbol=pthread_attr_setstacksize)
target_link_libraries(motionedit-server PRIVATE motionedit_server motionedit_model absl::flags_parse absl::flags_usage
  PkgConfig::GRPCPP ${CMAKE_DL_LIBS})
find_library(GRPCPP_REFLECTION grpc++_reflection REQUIRED)
target_link_libraries(motionedit-server PRIVATE -Wl,--no-as-needed ${GRPCPP_REFLECTION} -Wl,--as-needed)

# motionedit_server: the gRPC service, scheduler, metrics and config (links the
# LibTorch engine); motionedit-server: its main.
add_library(motionedit_server STATIC config.cc convert.cc job.cc metrics.cc scheduler.cc service.cc)
target_link_libraries(motionedit_server PUBLIC motionedit_model motionedit_proto motionedit_client prometheus-cpp::pull
  absl::flags absl::strings absl::str_format absl::time absl::status absl::statusor)
target_compile_definitions(motionedit_server PRIVATE
  MOTIONEDIT_DEFAULT_MODEL_DIR="${PROJECT_SOURCE_DIR}/assets/models/default")

add_executable(motionedit-server main.cc thread_stack.cc)
# thread_stack.cc interposes pthread_attr_setstacksize for civetweb (the metrics
# exposer): export it from the executable so that shared libraries bind to it.
target_link_options(motionedit-server PRIVATE -Wl,--export-dynamic-symbol=pthread_attr_setstacksize)
target_link_libraries(motionedit-server PRIVATE motionedit_server absl::flags_parse absl::flags_usage
  PkgConfig::GRPCPP ${CMAKE_DL_LIBS})
find_library(GRPCPP_REFLECTION grpc++_reflection REQUIRED)
target_link_libraries(motionedit-server PRIVATE -Wl,--no-as-needed ${GRPCPP_REFLECTION} -Wl,--as-needed)

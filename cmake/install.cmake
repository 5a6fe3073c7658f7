# install(): the binaries, the bundled model and samples, and the client SDK
# (motionedit::client with its headers, the motion library, the wire codec and
# the generated protos) with an exported package config, so that another CMake project can
#   find_package(motionedit REQUIRED)
#   target_link_libraries(app PRIVATE motionedit::client)
# (tests/find_package_consumer is such a project; the test installs the `sdk`
# component into a temporary prefix and builds it).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set_target_properties(motionedit_client PROPERTIES EXPORT_NAME client)
set_target_properties(motionedit_motion PROPERTIES EXPORT_NAME motion)
set_target_properties(motionedit_io PROPERTIES EXPORT_NAME io)
set_target_properties(motionedit_proto PROPERTIES EXPORT_NAME proto)
set_target_properties(motionedit_codec PROPERTIES EXPORT_NAME codec)
set_target_properties(motionedit_std_protos PROPERTIES EXPORT_NAME std_protos)
target_include_directories(motionedit_client PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

install(TARGETS motionedit_client motionedit_motion motionedit_io motionedit_codec motionedit_proto motionedit_std_protos
  EXPORT motionedit-targets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT sdk
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES client/client.h client/motion_proto.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/client COMPONENT sdk)
install(FILES proto/codec/motion_codec.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/proto/codec COMPONENT sdk)
install(DIRECTORY model/motion/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/model/motion COMPONENT sdk FILES_MATCHING PATTERN "*.h")
install(DIRECTORY model/io/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/model/io COMPONENT sdk FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_BINARY_DIR}/generated/model/motion/default_skeleton_json.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/model/motion COMPONENT sdk)
install(DIRECTORY ${PROJECT_BINARY_DIR}/proto/gen/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT sdk FILES_MATCHING PATTERN "*.h")
install(DIRECTORY proto/motionedit DESTINATION ${CMAKE_INSTALL_DATADIR}/motionedit/proto COMPONENT sdk)
install(EXPORT motionedit-targets NAMESPACE motionedit:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/motionedit COMPONENT sdk)
configure_package_config_file(cmake/motionedit-config.cmake.in
  ${PROJECT_BINARY_DIR}/motionedit-config.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/motionedit)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/motionedit-config-version.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/motionedit-config.cmake ${PROJECT_BINARY_DIR}/motionedit-config-version.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/motionedit COMPONENT sdk)

install(TARGETS motionedit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET motionedit-server)
  install(TARGETS motionedit-server motionedit-train RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY assets/models assets/samples DESTINATION ${CMAKE_INSTALL_DATADIR}/motionedit OPTIONAL)
endif()

# headtrack::core: the algorithm, its file formats and the simulator. No gRPC, Protobuf or Prometheus.
file(GLOB HEADTRACK_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cc)
add_library(headtrack_core STATIC ${HEADTRACK_CORE_SOURCES})
add_library(headtrack::core ALIAS headtrack_core)
target_include_directories(headtrack_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(headtrack_core
  PUBLIC Eigen3::Eigen absl::status absl::statusor absl::strings absl::str_format absl::span
         absl::synchronization Threads::Threads
  PRIVATE PNG::PNG ZLIB::ZLIB)

# headtrack-probe: the container health check and the deployment smoke driver (health, model list,
# remote training, many concurrent Track streams with exactly-once accounting). It talks to
# headtrackd only through the public proto, like any other client.
# Built as part of the main project (tests/deploy adds this directory), which provides
# headtrack_grpc_generate and headtrack::proto.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

set(HEADTRACK_PROBE_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
headtrack_grpc_generate(HEADTRACK_PROBE_HEALTH_SOURCES
  ROOT ${CMAKE_CURRENT_SOURCE_DIR}
  GEN_DIR ${HEADTRACK_PROBE_GEN_DIR}
  PROTOS health.proto)

add_executable(headtrack-probe headtrack_probe.cc ${HEADTRACK_PROBE_HEALTH_SOURCES})
target_compile_options(headtrack-probe PRIVATE -Wno-unused-parameter)
target_include_directories(headtrack-probe PRIVATE ${HEADTRACK_PROBE_GEN_DIR} ${PROJECT_SOURCE_DIR})
target_link_libraries(headtrack-probe PRIVATE headtrack::proto gRPC::grpc++ Threads::Threads)

# headtrack::server: the gRPC services, model repository, training runner and metrics.
# headtrackd: the server executable (adds server reflection, which the library leaves out so that
# test binaries can carry their own reflection client stubs).
find_package(gRPC CONFIG REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
# OpenSSL (which gRPC links too) checks the TLS certificate and key files at startup.
find_package(OpenSSL REQUIRED)

add_library(headtrack_server STATIC
  auth.cc
  auth_tls.cc
  background_loader.cc
  bench_service.cc
  drain_registry.cc
  embedded_model.cc
  frame_decoder.cc
  headtracker_service.cc
  metrics.cc
  model_repository.cc
  server.cc
  stall_watchdog.cc
  status_util.cc
  track_reactor.cc
  track_session.cc
  train_reactor.cc
  training_runner.cc)
add_library(headtrack::server ALIAS headtrack_server)
target_include_directories(headtrack_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(headtrack_server
  PUBLIC headtrack::core headtrack::proto gRPC::grpc++ absl::status absl::statusor absl::synchronization absl::time
  PRIVATE prometheus-cpp::pull prometheus-cpp::core absl::strings OpenSSL::Crypto)

add_executable(headtrackd main.cc)
target_link_libraries(headtrackd PRIVATE headtrack::server gRPC::grpc++_reflection)

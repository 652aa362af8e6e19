# headtrack::client: the client library. Depends on the generated proto, gRPC and Abseil only,
# never on core or server (a test checks the include lines).
find_package(gRPC CONFIG REQUIRED)

add_library(headtrack_client STATIC
  client.cc
  client_options.cc
  sequence_files.cc
  status_util.cc
  track_stream.cc)
add_library(headtrack::client ALIAS headtrack_client)
target_include_directories(headtrack_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(headtrack_client
  PUBLIC headtrack::proto gRPC::grpc++ absl::status absl::statusor absl::synchronization absl::time
  PRIVATE absl::strings Threads::Threads)

# A capture loop against a server: synthetic frames in, tracked heads out.
add_executable(headtrack_capture_loop examples/capture_loop.cc)
target_link_libraries(headtrack_capture_loop PRIVATE headtrack::client absl::strings)

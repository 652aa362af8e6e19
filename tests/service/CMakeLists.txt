# service_tests: the server, the client and the CLI against real servers on port 0 (in-process, and
# headtrackd as a subprocess for reflection, the ready line and SIGTERM).
# The test binary links headtrack::server but not gRPC's reflection library, so it can carry its own
# client stubs for the standard health and reflection protocols.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
headtrack_grpc_generate(SERVICE_TEST_PROTO_SOURCES
  ROOT ${CMAKE_CURRENT_SOURCE_DIR}/protos
  GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen
  PROTOS grpc/health/v1/health.proto grpc/reflection/v1alpha/reflection.proto)
add_library(service_test_protos STATIC ${SERVICE_TEST_PROTO_SOURCES})
target_compile_options(service_test_protos PRIVATE -w)
target_include_directories(service_test_protos PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_link_libraries(service_test_protos PUBLIC protobuf::libprotobuf gRPC::grpc++)

# The shared fixtures (service_test_util), compiled once for both test binaries.
add_library(service_test_util STATIC service_test_util.cc)
target_include_directories(service_test_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(service_test_util PUBLIC
  headtrack::server headtrack::client headtrack::core service_test_protos GTest::gtest)
target_compile_definitions(service_test_util PUBLIC
  HEADTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HEADTRACK_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

file(GLOB SERVICE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
add_executable(service_tests ${SERVICE_TEST_SOURCES})
target_link_libraries(service_tests PRIVATE service_test_util GTest::gtest_main)
# The subprocess tests run the real binaries.
add_dependencies(service_tests headtrackd headtrack)
gtest_discover_tests(service_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# soak_tests: the bounded soak (about 2 minutes under CI=true), run alone so that its load does not
# slow the other tests and their load does not disturb its memory figures.
add_executable(soak_tests soak/soak_test.cc)
target_link_libraries(soak_tests PRIVATE service_test_util GTest::gtest_main)
add_dependencies(soak_tests headtrackd)
gtest_discover_tests(soak_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE LABELS soak)

find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests mirror the sources: tests/core/x_test.cc tests core/x.{h,cc}.
file(GLOB HEADTRACK_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*_test.cc)
add_executable(core_tests ${HEADTRACK_CORE_TESTS})
target_link_libraries(core_tests PRIVATE headtrack::core GTest::gtest GTest::gtest_main GTest::gmock)
target_compile_definitions(core_tests PRIVATE
  HEADTRACK_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  HEADTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HEADTRACK_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

if(HEADTRACK_BUILD_SERVICE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/service)
  add_subdirectory(service)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/deploy)
  add_subdirectory(deploy)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
  add_subdirectory(fuzz)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench)
  add_subdirectory(bench)
endif()

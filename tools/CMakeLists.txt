# The `headtrack` command line. Each command lives in its own cmd_*.cc and registers itself.
file(GLOB HEADTRACK_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(headtrack ${HEADTRACK_TOOL_SOURCES})
target_link_libraries(headtrack PRIVATE headtrack::core)
if(TARGET headtrack::client)
  target_link_libraries(headtrack PRIVATE headtrack::client)
  target_compile_definitions(headtrack PRIVATE HEADTRACK_HAVE_CLIENT=1)
endif()

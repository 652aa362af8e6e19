# headtrack::proto: the generated Protobuf messages and gRPC stubs of headtrack.proto.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

# headtrack_grpc_generate(<out_var> ROOT <proto root> GEN_DIR <dir> PROTOS <files relative to ROOT>...)
# Runs protoc and grpc_cpp_plugin; the generated files keep their path below ROOT, so a proto at
# ROOT/a/b.proto is included as "a/b.pb.h" with GEN_DIR on the include path.
function(headtrack_grpc_generate out_var)
  cmake_parse_arguments(ARG "" "ROOT;GEN_DIR" "PROTOS" ${ARGN})
  set(outputs)
  foreach(rel IN LISTS ARG_PROTOS)
    get_filename_component(stem ${rel} NAME_WE)
    get_filename_component(dir ${rel} DIRECTORY)
    set(base ${ARG_GEN_DIR}/${dir}/${stem})
    set(files ${base}.pb.cc ${base}.pb.h ${base}.grpc.pb.cc ${base}.grpc.pb.h)
    add_custom_command(
      OUTPUT ${files}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${ARG_GEN_DIR}
      COMMAND protobuf::protoc
        --proto_path=${ARG_ROOT}
        --cpp_out=${ARG_GEN_DIR}
        --grpc_out=${ARG_GEN_DIR}
        --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
        ${ARG_ROOT}/${rel}
      DEPENDS ${ARG_ROOT}/${rel} protobuf::protoc gRPC::grpc_cpp_plugin
      COMMENT "Generating C++ for ${rel}"
      VERBATIM)
    list(APPEND outputs ${files})
  endforeach()
  set(${out_var} ${outputs} PARENT_SCOPE)
endfunction()

set(HEADTRACK_PROTO_GEN_DIR ${CMAKE_BINARY_DIR}/gen)
headtrack_grpc_generate(HEADTRACK_PROTO_SOURCES
  ROOT ${PROJECT_SOURCE_DIR}
  GEN_DIR ${HEADTRACK_PROTO_GEN_DIR}
  PROTOS proto/headtrack.proto)

add_library(headtrack_proto STATIC ${HEADTRACK_PROTO_SOURCES})
add_library(headtrack::proto ALIAS headtrack_proto)
# Generated code is not ours to keep warning-free.
target_compile_options(headtrack_proto PRIVATE -w)
target_include_directories(headtrack_proto PUBLIC ${HEADTRACK_PROTO_GEN_DIR})
target_link_libraries(headtrack_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)

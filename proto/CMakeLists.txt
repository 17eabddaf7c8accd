# proto: the gRPC/Protobuf contract (package auvhunt.v1), generated into its
# own target. Only server/, remote/ and clients/ link it.
set(AUVHUNT_PROTOS
  ${CMAKE_CURRENT_SOURCE_DIR}/auvhunt/v1/world.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/auvhunt/v1/learner.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/auvhunt/v1/rendezvous.proto)
set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(GEN_SRCS)
set(GEN_HDRS)
foreach(name world learner rendezvous)
  list(APPEND GEN_SRCS ${GEN_DIR}/auvhunt/v1/${name}.pb.cc ${GEN_DIR}/auvhunt/v1/${name}.grpc.pb.cc)
  list(APPEND GEN_HDRS ${GEN_DIR}/auvhunt/v1/${name}.pb.h ${GEN_DIR}/auvhunt/v1/${name}.grpc.pb.h)
endforeach()
find_program(GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
add_custom_command(
  OUTPUT ${GEN_SRCS} ${GEN_HDRS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN_DIR}
  COMMAND protobuf::protoc
    --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
    --cpp_out=${GEN_DIR}
    --grpc_out=${GEN_DIR}
    --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN}
    ${AUVHUNT_PROTOS}
  DEPENDS ${AUVHUNT_PROTOS}
  COMMENT "Generating C++ from auvhunt/v1/{world,learner,rendezvous}.proto")
add_library(auvhunt_proto ${GEN_SRCS})
target_include_directories(auvhunt_proto PUBLIC ${GEN_DIR})
target_link_libraries(auvhunt_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
# Generated code is not ours to warn about.
target_compile_options(auvhunt_proto PRIVATE -w)

# Conversions between the messages and the core structs.
add_library(auvhunt_wire wire.cc)
target_include_directories(auvhunt_wire PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_wire PUBLIC auvhunt_proto auvhunt_sim PRIVATE absl::strings)

# TLS and bearer tokens for both ends of the services.
add_library(auvhunt_credentials credentials.cc)
target_include_directories(auvhunt_credentials PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_credentials PUBLIC gRPC::grpc++ auvhunt_common PRIVATE absl::strings)

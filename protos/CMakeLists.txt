# The wire contract (DESIGN.md §4) and the standard gRPC protos our clients use.
avs_proto_library(NAME protos GRPC
  ROOT ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOS avs/v1/common.proto avs/v1/telemetry.proto avs/v1/command.proto
         avs/v1/robot_link.proto avs/v1/map.proto avs/v1/search.proto)

# grpc.health.v1 and server reflection (v1alpha, what gRPC 1.51 serves), from
# Debian's grpc-proto. Clients only: never link this next to grpc++_reflection,
# which registers its own copy of reflection.proto.
set(AVS_GRPC_PROTO_DIR /usr/share/grpc-proto CACHE PATH "Root of grpc-proto's .proto files")
avs_proto_library(NAME grpc_client_protos GRPC
  ROOT ${AVS_GRPC_PROTO_DIR}
  PROTOS grpc/health/v1/health.proto grpc/reflection/v1alpha/reflection.proto)

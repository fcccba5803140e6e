# The public API (.proto files under proto/hitchhike/v1/) arrives with the planning-server issue.
# Until then this only checks that the code generators the server needs are installed.
find_program(HH_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
find_program(HH_PROTOC protoc REQUIRED)

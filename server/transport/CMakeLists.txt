# Transport: the REST/JSON front end (rest/) and the gRPC services and server process (daemon/).
add_subdirectory(rest)
add_subdirectory(daemon)

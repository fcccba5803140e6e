add_executable(hj_bench hj_bench.cc)
target_link_libraries(hj_bench PRIVATE hh_core benchmark::benchmark)

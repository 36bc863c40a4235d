# bench: see issues

# NeMo training and query throughput (issue #3); prints JSON.
find_package(nlohmann_json REQUIRED)
add_executable(nemo_bench nemo_bench.cpp)
lhmp_target_options(nemo_bench)
target_link_libraries(nemo_bench PRIVATE lhmp::nemo nlohmann_json::nlohmann_json)

# bench: see issues

# NeMo training and query throughput (issue #3); prints JSON.
find_package(nlohmann_json REQUIRED)
add_executable(nemo_bench nemo_bench.cpp)
lhmp_target_options(nemo_bench)
target_link_libraries(nemo_bench PRIVATE lhmp::nemo nlohmann_json::nlohmann_json)

# Flow-aware planning on the ATC map (issue #6); prints JSON.
add_executable(planner_bench planner_bench.cpp)
lhmp_target_options(planner_bench)
target_compile_definitions(planner_bench PRIVATE LHMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(planner_bench PRIVATE lhmp::planner lhmp::io nlohmann_json::nlohmann_json)
if(TARGET lhmp_nemo)
  target_link_libraries(planner_bench PRIVATE lhmp::nemo)
  target_compile_definitions(planner_bench PRIVATE LHMP_BENCH_HAS_NEMO)
endif()
if(TARGET lhmp_stef)
  target_link_libraries(planner_bench PRIVATE lhmp::stef)
  target_compile_definitions(planner_bench PRIVATE LHMP_BENCH_HAS_STEF)
endif()

# Predictor rollout throughput on the ATC test split (issue #5); prints JSON.
find_package(nlohmann_json REQUIRED)
add_executable(predictor_bench predictor_bench.cpp)
lhmp_target_options(predictor_bench)
target_link_libraries(predictor_bench PRIVATE lhmp::predictor lhmp::predictor_config lhmp::io
                                              nlohmann_json::nlohmann_json)
if(TARGET lhmp_nemo)
  target_link_libraries(predictor_bench PRIVATE lhmp::nemo)
  target_compile_definitions(predictor_bench PRIVATE LHMP_BENCH_HAS_NEMO)
endif()

# Core MoD throughput (issue #2): Google Benchmark.
find_package(benchmark REQUIRED)
add_executable(mod_bench mod_bench.cpp)
lhmp_target_options(mod_bench)
target_compile_definitions(mod_bench PRIVATE LHMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(mod_bench PRIVATE lhmp::io lhmp::eval benchmark::benchmark)

# Classical MoD build times on the ATC train split (issue #4); prints JSON.
add_executable(cliff_bench cliff_bench.cpp)
lhmp_target_options(cliff_bench)
target_link_libraries(cliff_bench PRIVATE lhmp::cliff lhmp::stef lhmp::io nlohmann_json::nlohmann_json)

# Online NeMo update cost on a real ATC hour (issue #17); prints JSON.
if(TARGET lhmp_nemo)
  add_executable(update_bench update_bench.cpp)
  lhmp_target_options(update_bench)
  target_compile_definitions(update_bench PRIVATE LHMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(update_bench PRIVATE lhmp::nemo lhmp::io nlohmann_json::nlohmann_json)
endif()

# Python Map.log_likelihood vs the C++ batch call (issue #18): bench/python_bench.py runs this
# C++ side and its own, side by side; prints JSON.
if(TARGET lhmp_python)
  add_executable(python_bench_cpp python_bench_cpp.cpp)
  lhmp_target_options(python_bench_cpp)
  target_link_libraries(python_bench_cpp PRIVATE lhmp::io lhmp::eval lhmp::nemo lhmp::stef
                        nlohmann_json::nlohmann_json)
endif()

# Issue 20: load (CSV, .gz, .lhmpd cache), memory per sample and training throughput at 1x, 10x
# (and memory at 100x) the ATC day; prints JSON (docs/scaling.md).
if(TARGET lhmp_nemo)
  add_executable(scale_bench scale_bench.cpp)
  lhmp_target_options(scale_bench)
  find_package(ZLIB REQUIRED)
  target_link_libraries(scale_bench PRIVATE lhmp::nemo lhmp::io lhmp::viz nlohmann_json::nlohmann_json ZLIB::ZLIB)
  # Issue 37: it runs `lhmp eval-nll` (--lhmp overrides the path).
  target_compile_definitions(scale_bench PRIVATE LHMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    LHMP_BENCH_LHMP="$<IF:$<TARGET_EXISTS:lhmp>,$<TARGET_FILE:lhmp>,lhmp>")
endif()

# Training and prediction time of the learned MLP forecaster (issue 40); prints JSON.
add_executable(forecaster_bench forecaster_bench.cpp)
lhmp_target_options(forecaster_bench)
target_link_libraries(forecaster_bench PRIVATE lhmp::predictor lhmp::io nlohmann_json::nlohmann_json)

# Latency of a prediction-aware query with 5, 10, 20 people on ATC (issue #36); prints JSON.
add_executable(planner_people_bench planner_people_bench.cpp)
lhmp_target_options(planner_people_bench)
target_compile_definitions(planner_people_bench PRIVATE LHMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(planner_people_bench PRIVATE lhmp::people lhmp::predictor_config lhmp::io
                                                   nlohmann_json::nlohmann_json)

# Short, numbered, literate examples; built with the project and run by the tests.
add_executable(01_query_a_map 01_query_a_map.cpp)
lhmp_target_options(01_query_a_map)
target_link_libraries(01_query_a_map PRIVATE lhmp::io lhmp::nemo lhmp::stef)

add_executable(02_score_a_map 02_score_a_map.cpp)
lhmp_target_options(02_score_a_map)
target_link_libraries(02_score_a_map PRIVATE lhmp::io lhmp::eval lhmp::nemo lhmp::stef)

add_executable(03_predict_a_live_track 03_predict_a_live_track.cpp)
lhmp_target_options(03_predict_a_live_track)
target_link_libraries(03_predict_a_live_track PRIVATE lhmp::io lhmp::predictor)

add_executable(04_plan_with_the_flow 04_plan_with_the_flow.cpp)
lhmp_target_options(04_plan_with_the_flow)
target_link_libraries(04_plan_with_the_flow PRIVATE lhmp::io lhmp::occupancy lhmp::planner)

if(LHMP_BUILD_TESTS)
  add_test(NAME example_01_query_a_map
           COMMAND 01_query_a_map ${PROJECT_SOURCE_DIR}/data/atc/cliff_map_20121024_full_day.csv)
  # Any map the CLI reads: a NeMo model too (the README says so; it was refused as an unknown
  # format before the examples registered the backends).
  add_test(NAME example_01_query_a_nemo_model
           COMMAND 01_query_a_map ${PROJECT_SOURCE_DIR}/tests/data/nemo_v1_tiny.nemo)
  add_test(NAME example_02_score_a_map
           COMMAND 02_score_a_map ${PROJECT_SOURCE_DIR}/data/atc/cliff_map_20121024_full_day.csv
                   ${PROJECT_SOURCE_DIR}/data/atc/atc-1024-20_test.csv.gz)
  set_tests_properties(example_02_score_a_map PROPERTIES PASS_REGULAR_EXPRESSION "n = 1[0-9][0-9][0-9], NLL")
  add_test(NAME example_03_predict_a_live_track
           COMMAND 03_predict_a_live_track ${PROJECT_SOURCE_DIR}/data/atc/cliff_map_20121024_full_day.csv
                   ${PROJECT_SOURCE_DIR}/data/atc/atc-1024-20_test.csv.gz
                   ${CMAKE_CURRENT_BINARY_DIR}/example_03_predictions.csv)
  set_tests_properties(example_03_predict_a_live_track PROPERTIES
                       PASS_REGULAR_EXPRESSION "[0-9]+ predictions, mean FDE at 20 s = [0-9.]+ m")
  add_test(NAME example_04_plan_with_the_flow
           COMMAND 04_plan_with_the_flow ${PROJECT_SOURCE_DIR}/data/atc/map.yaml
                   ${PROJECT_SOURCE_DIR}/data/atc/cliff_map_20121024_full_day.csv
                   ${CMAKE_CURRENT_BINARY_DIR}/example_04_paths.csv)
  set_tests_properties(example_04_plan_with_the_flow PROPERTIES TIMEOUT 120)
endif()

# Short, numbered, literate examples; built with the project and run by the tests.
add_executable(01_query_a_map 01_query_a_map.cpp)
lhmp_target_options(01_query_a_map)
target_link_libraries(01_query_a_map PRIVATE lhmp::io)

add_executable(02_score_a_map 02_score_a_map.cpp)
lhmp_target_options(02_score_a_map)
target_link_libraries(02_score_a_map PRIVATE lhmp::io lhmp::eval)

if(LHMP_BUILD_TESTS)
  add_test(NAME example_01_query_a_map
           COMMAND 01_query_a_map ${PROJECT_SOURCE_DIR}/data/atc/cliff_map_20121024_full_day.csv)
  add_test(NAME example_02_score_a_map
           COMMAND 02_score_a_map ${PROJECT_SOURCE_DIR}/data/atc/cliff_map_20121024_full_day.csv
                   ${PROJECT_SOURCE_DIR}/data/atc/atc-1024-20_test.csv.gz)
  set_tests_properties(example_02_score_a_map PROPERTIES PASS_REGULAR_EXPRESSION "n = 1[0-9][0-9][0-9], NLL")
endif()

# Fuzz targets of every parser ("name|source|lib1,lib2|corpus folder"). In every build each target runs on its seed corpus as a test; with
# -DLHMP_FUZZ=ON and clang it is also built as a libFuzzer binary (scripts/fuzz runs them).
set(LHMP_FUZZ_TARGETS
  "data_readers|FuzzDataReaders.cpp|lhmp::io|data"
  "map_readers|FuzzMapReaders.cpp|lhmp::io|maps"
  "yaml|FuzzYaml.cpp|lhmp::io|yaml"
  "model_files|FuzzModelFiles.cpp|lhmp::nemo,lhmp::stef|models"
  "configs|FuzzConfigs.cpp|lhmp::nemo,lhmp::cliff,lhmp::stef,lhmp::predictor_config,lhmp::planner,lhmp::occupancy|configs"
  "replay|FuzzReplay.cpp|lhmp::nemo|replay"
  "lhmpd|FuzzDataCache.cpp|lhmp::io|lhmpd"
  "update_config|FuzzUpdateConfig.cpp|lhmp::nemo|update_config"
  "tensor_file|FuzzTensorFile.cpp|lhmp::nemo|tensor_file"
  "forecaster_files|FuzzForecasterFiles.cpp|lhmp::predictor|forecaster_files")

function(lhmp_add_fuzz_target spec)
  string(REPLACE "|" ";" parts "${spec}")
  list(GET parts 0 name)
  list(GET parts 1 source)
  list(GET parts 2 libs)
  list(GET parts 3 corpus)
  string(REPLACE "," ";" libs "${libs}")
  add_executable(fuzz_${name}_corpus ${source} FuzzCorpusDriver.cpp)
  lhmp_target_options(fuzz_${name}_corpus)
  target_link_libraries(fuzz_${name}_corpus PRIVATE ${libs})
  add_test(NAME fuzz_corpus_${name}
           COMMAND fuzz_${name}_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
  if(LHMP_FUZZ)
    add_executable(fuzz_${name} ${source})
    lhmp_target_options(fuzz_${name})
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${name} PRIVATE ${libs})
  endif()
endfunction()

foreach(spec ${LHMP_FUZZ_TARGETS})
  lhmp_add_fuzz_target("${spec}")
endforeach()

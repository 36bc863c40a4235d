find_package(GTest REQUIRED)
include(GoogleTest)

# Scratch files of the tests go to a folder of this build, not to a name shared in /tmp: two builds
# (two checkouts, or a sanitizer build beside the normal one) can run their tests at the same time.
set(LHMP_TEST_TMPDIR "${PROJECT_BINARY_DIR}/test-tmp")
file(MAKE_DIRECTORY "${LHMP_TEST_TMPDIR}")

# lhmp_add_test(NAME SOURCES a.cpp b.cpp LIBS lhmp::mod ...)
# One GoogleTest executable; its tests are registered with CTest one by one.
function(lhmp_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  lhmp_target_options(${name})
  # lhmp::io for lhmp::io::dataDir(): the tests on the larger recordings find them there.
  target_link_libraries(${name} PRIVATE ${T_LIBS} lhmp::io GTest::gtest GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    LHMP_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    LHMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    LHMP_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 600 ENVIRONMENT "TMPDIR=${LHMP_TEST_TMPDIR}")
endfunction()

lhmp_add_test(test_mod_core
  SOURCES mod/MixtureTest.cpp mod/DiscreteMapTest.cpp mod/MapSequenceTest.cpp mod/RegistryTest.cpp
          mod/CandidateLocationsTest.cpp mod/AtomicFileTest.cpp
  LIBS lhmp::mod)

lhmp_add_test(test_occupancy SOURCES occupancy/OccupancyMapTest.cpp LIBS lhmp::occupancy)
lhmp_add_test(test_viz SOURCES viz/CanvasTest.cpp viz/PredictionFigureTest.cpp viz/KdeRegionTest.cpp
  LIBS lhmp::viz)
# lhmp view: the page's data and, in headless chromium, the page itself (skips without chromium).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json REQUIRED)
lhmp_add_test(test_view SOURCES viz/ViewTest.cpp
  LIBS lhmp::view opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
if(TARGET lhmp)
  add_dependencies(test_view lhmp)  # View.CommandTakesEveryFlagOnTheShippedData runs it
endif()

lhmp_add_test(test_predictor
  SOURCES predictor/PredictorTest.cpp predictor/EvaluationTest.cpp predictor/PredictConfigTest.cpp
    predictor/NeighboursTest.cpp
    predictor/PointPredictionTest.cpp predictor/RolloutShapingTest.cpp
    predictor/ComponentDrawTest.cpp predictor/KdeMetricTest.cpp
    predictor/CalibrationTest.cpp predictor/SamplerNoiseTest.cpp predictor/SamplerModeTest.cpp
    predictor/PoolPredictorTest.cpp
  LIBS lhmp::predictor lhmp::predictor_config lhmp::io)
find_package(nlohmann_json REQUIRED)
lhmp_add_test(test_predictor_report SOURCES predictor/ReportTest.cpp predictor/KdeRegionMetricTest.cpp
  LIBS lhmp::predictor_report lhmp::viz lhmp::io nlohmann_json::nlohmann_json opencv_imgproc
       opencv_imgcodecs)

lhmp_add_test(test_cliff SOURCES cliff/CliffTest.cpp cliff/OnlineCliffTest.cpp cliff/CliffConfigTest.cpp
  cliff/PresetOptionsTest.cpp LIBS lhmp::cliff)
# The authors_python preset against the authors' shipped ATC maps (skips without the data).
lhmp_add_test(test_cliff_authors SOURCES cliff/AuthorsConformanceTest.cpp
  LIBS lhmp::cliff lhmp::io lhmp::eval)

lhmp_add_test(test_io SOURCES io/DataReadersTest.cpp io/MapIOTest.cpp io/DataDirTest.cpp
  io/ConfigBindingTest.cpp LIBS lhmp::io)

lhmp_add_test(test_nemo
  SOURCES nemo/NemoGradientTest.cpp nemo/NemoModelTest.cpp nemo/NemoTrainerTest.cpp
          nemo/NetworkBatchTest.cpp nemo/NemoUpdateTest.cpp nemo/CoverageTest.cpp
          nemo/TorchImportTest.cpp nemo/NemoEnsembleTest.cpp
  LIBS lhmp::nemo)
# Issue 20: compact data, fast loading, data cache, data-parallel training (tests/scale/).
lhmp_add_test(test_scale SOURCES scale/TrainGoldenTest.cpp scale/DataCacheTest.cpp LIBS lhmp::nemo)
# mpirun -np 2 lhmp train --distributed = the single-process model (test NLL within 1e-6), exact
# resume, the .lhmpd cache read like the CSV (docs/scaling.md).
if(TARGET lhmp AND LHMP_MPI AND MPIEXEC_EXECUTABLE)
  add_test(NAME mpi_train_distributed
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scale/mpi_train_test.sh $<TARGET_FILE:lhmp>
                   ${MPIEXEC_EXECUTABLE})
  set_tests_properties(mpi_train_distributed PROPERTIES TIMEOUT 300)
endif()
# The communicator of lhmp train --distributed (apps/lhmp/Distributed.*) in a one-rank world, and
# the trainer's world_size / rank_train_samples with it and with a fake two-rank world (threads).
if(TARGET lhmp)
  lhmp_add_test(test_distributed SOURCES apps/DistributedTest.cpp
    ${PROJECT_SOURCE_DIR}/apps/lhmp/Distributed.cpp LIBS lhmp::nemo)
  target_include_directories(test_distributed PRIVATE ${PROJECT_SOURCE_DIR}/apps/lhmp)
  if(LHMP_MPI AND MPI_CXX_FOUND)
    target_link_libraries(test_distributed PRIVATE MPI::MPI_CXX)
    target_compile_definitions(test_distributed PRIVATE LHMP_HAVE_MPI=1)
  else()
    target_compile_definitions(test_distributed PRIVATE LHMP_HAVE_MPI=0)
  endif()
endif()
# Issue 40: lhmp::nn and the learned forecaster.
lhmp_add_test(test_nn SOURCES nn/NnTest.cpp LIBS lhmp::nn)
lhmp_add_test(test_forecaster SOURCES predictor/ForecasterTest.cpp predictor/ForecasterRoutesTest.cpp predictor/ForecasterLaplaceTest.cpp predictor/ForecasterCorrelatedTest.cpp predictor/ForecasterMapPathTest.cpp predictor/ForecasterFrameTest.cpp predictor/ForecasterTargetTest.cpp predictor/ForecasterPositionTest.cpp
              LIBS lhmp::predictor lhmp::nn)
# Issue 40 item 5: the mixture forecaster's modes on Prediction and in the --png-modes picture.
lhmp_add_test(test_forecaster_modes SOURCES predictor/ForecasterModesTest.cpp
              LIBS lhmp::predictor lhmp::nn lhmp::predictor_report lhmp::viz)
lhmp_add_test(test_eval SOURCES eval/NllTest.cpp LIBS lhmp::eval)
# One conformance suite for every map of dynamics (support/ModConformance.hpp): ctest -R Conformance.
lhmp_add_test(test_conformance SOURCES conformance/ModConformanceTest.cpp
  LIBS lhmp::io lhmp::cliff lhmp::stef lhmp::nemo)
lhmp_add_test(test_planner SOURCES planner/FlowCostTest.cpp planner/PlannerTest.cpp LIBS lhmp::planner)
lhmp_add_test(test_plan_people SOURCES planner/PeopleTest.cpp LIBS lhmp::people lhmp::planner)
find_package(nlohmann_json REQUIRED)
if(TARGET lhmp)
  lhmp_add_test(test_cli SOURCES apps/LhmpCliTest.cpp apps/CliNumbersTest.cpp
    LIBS nlohmann_json::nlohmann_json)
  add_dependencies(test_cli lhmp)
endif()
lhmp_add_test(test_stef SOURCES stef/StefTest.cpp stef/StefPresetTest.cpp LIBS lhmp::stef)
lhmp_add_test(test_classical SOURCES classical/BuildMapTest.cpp LIBS lhmp::classical)
if(TARGET lhmp)
  lhmp_add_test(test_classical_cli SOURCES cliff/BuildCliTest.cpp LIBS nlohmann_json::nlohmann_json)
  add_dependencies(test_classical_cli lhmp)
endif()
# Every written map reads back under any name; progress logs and --quiet (shipped data only).
if(TARGET lhmp)
  lhmp_add_test(test_cli_formats_progress
    SOURCES apps/MapFormatsCliTest.cpp apps/ProgressCliTest.cpp
    LIBS lhmp::io nlohmann_json::nlohmann_json)
  add_dependencies(test_cli_formats_progress lhmp)
endif()

# Issue 37: eval-nll in chunks gives the whole-file results (shipped data only).
if(TARGET lhmp)
  lhmp_add_test(test_eval_stream_cli SOURCES apps/EvalNllStreamTest.cpp
    LIBS lhmp::io nlohmann_json::nlohmann_json)
  add_dependencies(test_eval_stream_cli lhmp)
endif()

# lhmp update end to end (shipped data only).
if(TARGET lhmp)
  lhmp_add_test(test_update_cli SOURCES apps/UpdateCliTest.cpp
    LIBS lhmp::nemo nlohmann_json::nlohmann_json)
  add_dependencies(test_update_cli lhmp)
endif()

# The installed package works for a consumer project (find_package(lhmp)).
add_test(NAME cmake_export_consumer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cmake_export/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(cmake_export_consumer PROPERTIES TIMEOUT 600)

add_subdirectory(fuzz)

if(TARGET lhmp)
  lhmp_add_test(test_forecaster_cli SOURCES predictor/ForecasterCliTest.cpp
    LIBS nlohmann_json::nlohmann_json)
  add_dependencies(test_forecaster_cli lhmp)
endif()
if(TARGET lhmp)
  lhmp_add_test(test_pool_cli SOURCES predictor/PoolCliTest.cpp
    LIBS nlohmann_json::nlohmann_json)
  add_dependencies(test_pool_cli lhmp)
endif()
if(TARGET lhmp)
  lhmp_add_test(test_predictor_cli SOURCES predictor/PredictCliTest.cpp
    LIBS nlohmann_json::nlohmann_json)
  add_dependencies(test_predictor_cli lhmp)
endif()
if(TARGET lhmp)
  find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
  lhmp_add_test(test_planner_cli SOURCES planner/PlanCliTest.cpp
    LIBS nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs)
  add_dependencies(test_planner_cli lhmp)
endif()

# Interrupted work: SIGKILL during lhmp train / lhmp build (issue #8).
if(TARGET lhmp)
  add_test(NAME kill_train_and_build
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/reliability/kill_test.sh $<TARGET_FILE:lhmp> ${PROJECT_SOURCE_DIR})
  set_tests_properties(kill_train_and_build PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
endif()

# One loaded map of each backend queried from many threads while predicting and planning (#8).
lhmp_add_test(test_concurrency SOURCES reliability/ConcurrencyStressTest.cpp
  LIBS lhmp::io lhmp::nemo lhmp::stef lhmp::predictor lhmp::planner lhmp::occupancy)
lhmp_add_test(test_bad_numbers SOURCES reliability/BadNumbersTest.cpp
  LIBS lhmp::io lhmp::eval lhmp::cliff lhmp::stef lhmp::nemo lhmp::predictor)

# scripts/get-data on a synthetic source list, and the shipped list's shape.
add_test(NAME get_data COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/get_data_test.sh ${PROJECT_SOURCE_DIR})

# The reproduction report generator on a synthetic output folder (issue #7).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME reproduce_report
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/report_test.sh ${PROJECT_SOURCE_DIR})
  # Comments and docstrings against the code (issue 37): predictor_tune.py's start values, the
  # NeMo coverage's scale.
  add_test(NAME docs_claims
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/docs_claims_test.py
                   ${PROJECT_SOURCE_DIR})
  # The experiments layer (issue 38): experiments/common.py's splits, tuning guard, configs and
  # statistics, and every entry's docstring, guard and listing (experiments/README.md).
  add_test(NAME experiments
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/experiments_test.py
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(experiments PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
endif()

# lhmp import-torch against PyTorch (docs/import-torch.md): random official-structure models, head
# values within 1e-5 and per-sample ATC NLL within 1e-4. Needs Debian's /usr/bin/python3 with
# python3-torch; the script exits 77 (skipped) without torch.
add_executable(nemo_head_dump nemo/nemo_head_dump.cpp)
lhmp_target_options(nemo_head_dump)
target_link_libraries(nemo_head_dump PRIVATE lhmp::nemo)
if(TARGET lhmp AND EXISTS /usr/bin/python3)
  add_test(NAME torch_import_golden
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/nemo/torch_golden_test.py
                   $<TARGET_FILE:lhmp> $<TARGET_FILE:nemo_head_dump> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/torch_import_golden)
  set_tests_properties(torch_import_golden PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
  # The NeMo group's real ATC checkpoints (optional files of scripts/get-data) against a float64
  # PyTorch reference on the whole ATC test split; skipped (77) without them, the ATC test files or
  # torch.
  add_test(NAME torch_import_real
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/nemo/torch_real_checkpoints_test.py
                   $<TARGET_FILE:lhmp> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/torch_import_real
                   ${LHMP_DATA_DIR})
  set_tests_properties(torch_import_real PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
elseif(TARGET lhmp)
  message(STATUS "torch_import_golden: /usr/bin/python3 not found; the import-torch golden test is skipped")
endif()

# The standard KDE-NLL against SciPy's gaussian_kde on recorded rollouts (issue #35). Needs Debian's
# /usr/bin/python3 with python3-scipy (scripts/setup-deps, tests only); exits 77 (skipped) without.
if(TARGET lhmp AND EXISTS /usr/bin/python3)
  add_test(NAME kde_nll_scipy
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/predictor/kde_scipy_test.py
                   $<TARGET_FILE:lhmp> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/kde_nll_scipy)
  set_tests_properties(kde_nll_scipy PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

# The Python module (docs/python.md): pytest on tests/python against the CLI of this build, and the
# end-to-end example, so that neither can rot. Registered only when the module is built.
if(TARGET lhmp_python AND TARGET lhmp)
  set(lhmp_python_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "LHMP_CLI=$<TARGET_FILE:lhmp>"
                      "LHMP_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "PYTHONDONTWRITEBYTECODE=1")
  add_test(NAME python_pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  add_test(NAME python_example
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/end_to_end.py
                   --out ${CMAKE_CURRENT_BINARY_DIR}/python_example --epochs 2 --threads 2)
  set_tests_properties(python_pytest python_example PROPERTIES
                       ENVIRONMENT "${lhmp_python_env}" TIMEOUT 300)
endif()

# Compressed input must end properly (issue 37): truncated, cut, corrupt and padded gzip streams
# through every LineReader-based reader, and lhmp eval-nll on a truncated recording; what the fuzz
# targets of the replay, tensor-file and .lhmpd readers found.
find_package(ZLIB REQUIRED)
lhmp_add_test(test_input_integrity SOURCES io/GzipIntegrityTest.cpp io/ReaderRegressionTest.cpp
  LIBS lhmp::io lhmp::nemo ZLIB::ZLIB)
if(TARGET lhmp)
  lhmp_add_test(test_gzip_cli SOURCES apps/GzipCliTest.cpp
    LIBS ZLIB::ZLIB nlohmann_json::nlohmann_json)
  add_dependencies(test_gzip_cli lhmp)
endif()

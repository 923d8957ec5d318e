find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

# Every test binary: what `make test-sanitize` builds (the CLI's tests do not run sanitized).
add_custom_target(tactex_test_binaries)

# One test binary per module; ctest sees every TEST through gtest_discover_tests.
function(tactex_add_test_binary name)
  add_executable(${name} ${ARGN})
  add_dependencies(tactex_test_binaries ${name})
  target_link_libraries(${name} PRIVATE tactex::tactex tactex_warnings GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    TACTEX_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/testdata"
    TACTEX_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    TACTEX_YCB_DIR="${PROJECT_SOURCE_DIR}/../shared/meshes/ycb"
    TACTEX_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test-cache")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

tactex_add_test_binary(tactex_common_tests
  common/thread_pool_test.cc
  common/execution_context_test.cc
  common/parallel_for_test.cc
)
# The shared test helpers of tests/testing/ that can fail, tested on their own.
tactex_add_test_binary(tactex_testing_tests
  testing/expect_throws_message_test.cc
)
tactex_add_test_binary(tactex_geometry_tests
  geometry/table_pose_test.cc
  geometry/mesh_test.cc
  geometry/ply_check_test.cc
  geometry/stl_check_test.cc
  geometry/signed_distance_field_test.cc
  geometry/rigid_motion_test.cc
  geometry/convex_decomposition_test.cc
)
tactex_add_test_binary(tactex_model_tests
  model/hand_model_test.cc
  model/wrt_test.cc
  model/object_model_test.cc
  model/workspace_test.cc
  model/motion_plan_test.cc
)
tactex_add_test_binary(tactex_belief_tests
  belief/adaptive_grid_test.cc
  belief/pose_grid_test.cc
  belief/belief_test.cc
)
tactex_add_test_binary(tactex_estimation_tests
  estimation/observation_model_test.cc
  estimation/transition_model_test.cc
  estimation/filter_test.cc
  estimation/geometric_simulator_test.cc
  estimation/filter_exactness_test.cc
  # Today's update, the exactness test's reference (see the files' heading).
  estimation/reference/observation_model.cc
  estimation/reference/transition_model.cc
  estimation/reference/filter.cc
)
tactex_add_test_binary(tactex_planning_tests
  planning/risk_test.cc
  planning/policy_test.cc
  planning/nominal_observations_test.cc
  planning/observation_clusters_test.cc
  planning/lookahead_test.cc
  planning/lookahead_exactness_test.cc
  # The search before its speed-up, the exactness test's reference (see the files' heading).
  planning/reference/lookahead.cc
  planning/info_policy_test.cc
  planning/compiled_model_test.cc
  planning/diagnostics_test.cc
)
tactex_add_test_binary(tactex_experiment_tests
  experiment/statistics_test.cc
  experiment/report_test.cc
  experiment/report_html_test.cc
  experiment/figures_test.cc
  experiment/episode_test.cc
  experiment/episode_view_test.cc
  experiment/push_survey_test.cc
  experiment/info_episode_test.cc
  experiment/suite_test.cc
  experiment/goal_calibration_test.cc
  experiment/object_check_test.cc
  experiment/results_test.cc
  experiment/runner_test.cc
  experiment/episode_reproducibility_test.cc
  experiment/object_synthesis_test.cc
)
tactex_add_test_binary(tactex_world_tests
  world/scene_test.cc
  world/mujoco_world_test.cc
  world/geometric_world_test.cc
  world/simulated_world_test.cc
  world/world_agreement_test.cc
  world/object_set_test.cc
  world/ycb_objects_test.cc
  io/json_test.cc
  io/config_json_test.cc
)

# Every shipped object's actions, printed bit for bit: two builds that print the same simulate
# the same (tests/world/simulate_identity.sh). A tool, not a test.
add_executable(tactex_simulate_fingerprint world/simulate_fingerprint.cc)
target_link_libraries(tactex_simulate_fingerprint PRIVATE tactex::tactex tactex_warnings)
target_compile_definitions(tactex_simulate_fingerprint PRIVATE
  TACTEX_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

# The lookahead search's results on fixed beliefs of the drill and the long box, printed bit
# for bit: two builds that print the same search the same. A tool, not a test.
add_executable(tactex_lookahead_fingerprint planning/lookahead_fingerprint.cc)
target_link_libraries(tactex_lookahead_fingerprint PRIVATE tactex::tactex tactex_warnings)
target_include_directories(tactex_lookahead_fingerprint PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(tactex_lookahead_fingerprint PRIVATE
  TACTEX_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  TACTEX_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test-cache")

# `tactex report` on synthetic results folders: tables, figures, and bad results.
add_test(NAME cli_report_tests
  COMMAND ${CMAKE_COMMAND} -E env TACTEX=$<TARGET_FILE:tactex_cli>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/report_test.sh)

# The fuzz targets' seeds and every input a fuzzer once crashed on, replayed through the same
# entry points (tests/fuzz/; the fuzzers themselves are built by `make fuzz`).
tactex_add_test_binary(tactex_fuzz_regression_tests
  fuzz/fuzz_regression_test.cc
  fuzz/fuzz_targets.cc
)
target_compile_definitions(tactex_fuzz_regression_tests PRIVATE
  TACTEX_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz")

# The CLI, end to end: bad input gives one line on stderr and a non-zero exit.
add_test(NAME cli_tests
  COMMAND ${CMAKE_COMMAND} -E env TACTEX=$<TARGET_FILE:tactex_cli>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh)

# `tactex experiment` end to end: results files, resume, torn lines, SIGKILL, refusals.
add_test(NAME cli_experiment_tests
  COMMAND ${CMAKE_COMMAND} -E env TACTEX=$<TARGET_FILE:tactex_cli>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/experiment_test.sh)

# `tactex calibrate` end to end: a small calibration, --write, --resume, refusals.
add_test(NAME cli_calibrate_tests
  COMMAND ${CMAKE_COMMAND} -E env TACTEX=$<TARGET_FILE:tactex_cli>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/calibrate_test.sh)

# `tactex synthesize` end to end: the can's mesh to a folder that loads and passes
# `tactex objects --check`; bad input (no mesh, a mass <= 0, an open mesh) refused.
add_test(NAME cli_synthesize_tests
  COMMAND ${CMAKE_COMMAND} -E env TACTEX=$<TARGET_FILE:tactex_cli>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/synthesize_test.sh)

# Every row of docs/errors.md: each bad input's message and exit status.
add_test(NAME errors_tests
  COMMAND ${CMAKE_COMMAND} -E env TACTEX=$<TARGET_FILE:tactex_cli>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/errors_test.sh)

# scripts/fit_transition.py, which fitted the transition model's defaults (docs/estimation.md).
add_test(NAME fit_transition_tests
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/fit_transition_test.py)

# Which module may include which (docs/architecture.md): a wrong include fails here.
add_test(NAME include_directions_tests
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/architecture/include_directions_test.py
          ${PROJECT_SOURCE_DIR})

# The episode viewer in a real browser (headless chromium through the DevTools protocol): the
# page loads without a console error or a request, draws, and follows its slider.
add_test(NAME viewer_browser_tests
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/viewer_test.py
          --tactex $<TARGET_FILE:tactex_cli>)
set_tests_properties(viewer_browser_tests PROPERTIES TIMEOUT 120)

# scripts/contact_residuals.py, whose fit gave the contact factor's sigmas (docs/estimation.md).
add_test(NAME contact_residuals_tests
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/contact_residuals_test.py)

# scripts/sensor_agreement.py, which compares the nominal world's readings with MuJoCo's
# (docs/planning.md, "Calibration").
add_test(NAME sensor_agreement_tests
  COMMAND ${CMAKE_COMMAND} -E env TACTEX=$<TARGET_FILE:tactex_cli>
          python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/sensor_agreement_test.py)

# Long tests first under `ctest -j` (tests/test_costs.cmake). Keep this last: it sets COST on
# the tests added above.
include(test_costs.cmake)

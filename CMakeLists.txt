cmake_minimum_required(VERSION 3.22)
project(tactex VERSION 0.1.0 LANGUAGES CXX)

option(TACTEX_BUILD_TESTS "Build the unit tests" ON)
option(TACTEX_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(TACTEX_WERROR "Treat warnings as errors (CI)" OFF)
option(TACTEX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TACTEX_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; see `make fuzz`)" OFF)
option(TACTEX_BUILD_PYTHON "Build the Python module when pybind11 is found (docs/python.md)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.3 REQUIRED CONFIG)
find_package(assimp REQUIRED CONFIG)
find_package(CGAL REQUIRED CONFIG)
find_package(mujoco REQUIRED CONFIG)
find_package(yaml-cpp REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(Threads REQUIRED)
# Boost.Math (header-only here): the binomial and Student-t intervals of `tactex report`.
find_package(Boost 1.74 REQUIRED CONFIG COMPONENTS headers)
# cmark-gfm renders report.md as report.html. Debian ships no CMake config for it, only
# libcmark-gfm.pc, whose Libs name the GFM extensions library as well.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CMARK_GFM REQUIRED IMPORTED_TARGET libcmark-gfm>=0.29)
# HACD (Khaled Mamou's hierarchical approximate convex decomposition), which `tactex
# synthesize` uses for an object's convex parts. Debian's libbullet-extras-dev ships it with
# no CMake config or .pc file, so the header and the library are found by name.
find_path(TACTEX_HACD_INCLUDE_DIR HACD/hacdHACD.h PATH_SUFFIXES bullet)
find_library(TACTEX_HACD_LIBRARY HACD)
if(NOT TACTEX_HACD_INCLUDE_DIR OR NOT TACTEX_HACD_LIBRARY)
  message(FATAL_ERROR "HACD not found (HACD/hacdHACD.h: '${TACTEX_HACD_INCLUDE_DIR}', libHACD: "
                      "'${TACTEX_HACD_LIBRARY}'): install Debian's libbullet-extras-dev "
                      "(bash scripts/install-deps.sh)")
endif()
add_library(tactex_hacd INTERFACE)
target_include_directories(tactex_hacd SYSTEM INTERFACE ${TACTEX_HACD_INCLUDE_DIR})
target_link_libraries(tactex_hacd INTERFACE ${TACTEX_HACD_LIBRARY})

# Warnings for our own targets only.
add_library(tactex_warnings INTERFACE)
target_compile_options(tactex_warnings INTERFACE -Wall -Wextra $<$<BOOL:${TACTEX_WERROR}>:-Werror>
  # GCC 12 reports false -Wrestrict overlaps inside std::string concatenation (GCC PR105329).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>
  # Aggregates with default member initializers are meant to be initialized in part
  # (`Decision{.wrt = ..., .reason = ...}`), which GCC's -Wextra reports.
  -Wno-missing-field-initializers)
# Sanitized builds stop at the first report: UBSan does not recover, so a finding fails the
# test that triggered it (`make test-sanitize`, `make fuzz`).
if(TACTEX_SANITIZE)
  target_compile_options(tactex_warnings INTERFACE -fsanitize=address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer
                         # GCC 12 at -O1 with AddressSanitizer reports std::regex's own
                         # std::function members as maybe uninitialized (GCC PR105616); the
                         # Release build keeps the warning.
                         $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  target_link_options(tactex_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(TACTEX_FUZZ)
  target_compile_options(tactex_warnings INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(tactex_warnings INTERFACE -fsanitize=address,undefined)
endif()

set(TACTEX_SOURCES
  # common
  src/common/thread_pool.cc
  src/common/execution_context.cc
  src/common/parallel_for.cc
  # geometry
  src/geometry/table_pose.cc
  src/geometry/mesh.cc
  src/geometry/ply_check.cc
  src/geometry/stl_check.cc
  src/geometry/signed_distance_field.cc
  src/geometry/rigid_motion.cc
  src/geometry/convex_decomposition.cc
  # model
  src/model/hand_model.cc
  src/model/wrt.cc
  src/model/object_model.cc
  src/model/workspace.cc
  src/model/motion_plan.cc
  # belief
  src/belief/adaptive_grid.cc
  src/belief/pose_grid.cc
  src/belief/belief.cc
  # estimation
  src/estimation/observation_model.cc
  src/estimation/transition_model.cc
  src/estimation/filter.cc
  src/estimation/geometric_simulator.cc
  # planning
  src/planning/risk.cc
  src/planning/policy.cc
  src/planning/nominal_observations.cc
  src/planning/observation_clusters.cc
  src/planning/compiled_model.cc
  src/planning/lookahead.cc
  src/planning/info_policy.cc
  src/planning/diagnostics.cc
  # world
  src/world/scene.cc
  src/world/simulated_world.cc
  src/world/mujoco_world.cc
  src/world/geometric_world.cc
  # io
  src/io/json.cc
  # experiment
  src/experiment/statistics.cc
  src/experiment/report.cc
  src/experiment/report_html.cc
  src/experiment/figures.cc
  src/experiment/episode.cc
  src/experiment/episode_view.cc
  src/experiment/push_survey.cc
  src/experiment/goal_calibration.cc
  src/experiment/object_check.cc
  src/experiment/object_synthesis.cc
  src/experiment/suite.cc
  src/experiment/results.cc
  src/experiment/runner.cc
)

add_library(tactex ${TACTEX_SOURCES})
add_library(tactex::tactex ALIAS tactex)
target_compile_features(tactex PUBLIC cxx_std_20)
target_include_directories(tactex
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tactex
  PUBLIC Eigen3::Eigen mujoco::mujoco nlohmann_json::nlohmann_json
  PRIVATE tactex_warnings assimp::assimp CGAL::CGAL yaml-cpp Boost::headers
          Threads::Threads PkgConfig::CMARK_GFM tactex_hacd)
# CGAL's target adds -frounding-math to every source; under it GCC 12 builds Boost.Math's
# ibeta_inv so that it returns NaN or loses seven digits (checked by statistics_test.cc).
# The statistics use no CGAL, so they are built with the default rounding assumption.
set_source_files_properties(src/experiment/statistics.cc PROPERTIES COMPILE_OPTIONS -fno-rounding-math)
# Where the shipped data (hands, objects) lives when running from the build tree.
target_compile_definitions(tactex PRIVATE TACTEX_SOURCE_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
# The version every result line records (tactex::experiment::TactexVersion); on this one
# file so that a version bump recompiles only it.
set_source_files_properties(src/experiment/results.cc PROPERTIES
  COMPILE_DEFINITIONS TACTEX_VERSION="${PROJECT_VERSION}")

add_subdirectory(apps/tactex)

if(TACTEX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TACTEX_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
# Not in sanitized builds: an ASan-built extension loads only into a python run under
# LD_PRELOAD of the ASan runtime (tests/sanitizer/skip.txt).
if(TACTEX_BUILD_PYTHON AND NOT TACTEX_SANITIZE AND NOT TACTEX_FUZZ)
  # The module links the static library into a shared object. Set whether or not pybind11 is
  # found, so that a build folder configured before pybind11 was installed (`make demo`, whose
  # packages leave it out) keeps the library's objects when `make test` finds it.
  set_target_properties(tactex PROPERTIES POSITION_INDEPENDENT_CODE ON)
  add_subdirectory(python)
endif()
if(TACTEX_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

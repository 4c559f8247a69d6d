cmake_minimum_required(VERSION 3.20)
project(cdcsynth VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
include(CTest)  # BUILD_TESTING (ON by default)
option(CDCSYNTH_NATIVE "Tune for this machine's CPU (-march=native)" OFF)
if(CDCSYNTH_NATIVE)
  add_compile_options(-march=native)
  # GCC 12 warns falsely about AVX-512 code in Eigen: "__Y may be used uninitialized", and
  # "array subscript partly outside array bounds" for packets past a VecN's runtime size,
  # which Eigen never reads (the size is at most kMaxDof).
  add_compile_options(-Wno-maybe-uninitialized -Wno-array-bounds)
endif()
# Aggregates initialised with their leading members only (the rest default) are intended.
add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)

# Robustness builds (docs/robustness.md; scripts/test --full, scripts/fuzz), with clang:
#   CDCSYNTH_SANITIZE  everything under AddressSanitizer + UndefinedBehaviorSanitizer,
#                      float-cast-overflow included (out-of-range double -> integer), any
#                      report fatal;
#   CDCSYNTH_FUZZ      also the libFuzzer targets of tests/fuzz/ (the code is compiled with
#                      coverage instrumentation in the library, so one build serves the tests and the fuzzers).
option(CDCSYNTH_SANITIZE "Build with -fsanitize=address,undefined,float-cast-overflow" OFF)
option(CDCSYNTH_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; implies CDCSYNTH_SANITIZE)" OFF)
if(CDCSYNTH_FUZZ)
  set(CDCSYNTH_SANITIZE ON)
endif()
if(CDCSYNTH_SANITIZE)
  set(CDCSYNTH_SAN_FLAGS -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
      -fno-omit-frame-pointer)
  # Line tables only: sanitizer and fuzzer stacks keep file:line, and a clean build is about
  # a quarter faster than with full -g (measured per file with clang 14).
  add_compile_options(${CDCSYNTH_SAN_FLAGS} -gline-tables-only)
  add_link_options(${CDCSYNTH_SAN_FLAGS})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(urdfdom REQUIRED)
# The URDF loader reads the XML itself too (lines, raw values) with TinyXML, the parser
# urdfdom uses, and routes urdfdom's console_bridge messages into its own errors.
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)
pkg_check_modules(CONSOLE_BRIDGE REQUIRED IMPORTED_TARGET console_bridge)
find_package(Boost REQUIRED COMPONENTS program_options)

# The library, layer by layer (docs/architecture.md): io <- model <- dynamics <- control <-
# {analysis, sim, codegen} <- schema <- studies <- report. The command-line front end (src/cli) is the executable.
set(CDCSYNTH_LIB_SOURCES
  src/io/errors.cpp src/io/output.cpp src/io/parallel.cpp src/io/sha256.cpp
  src/model/controller_kinds.cpp src/model/limits.cpp src/model/robot.cpp src/model/spec.cpp src/model/spec_robot.cpp
  src/model/units.cpp src/model/urdf.cpp src/model/urdf_xml.cpp src/model/yaml_reader.cpp
  src/dynamics/algorithms.cpp src/dynamics/evaluate.cpp src/dynamics/forward_kernel.cpp
  src/dynamics/interval_algorithms.cpp
  src/control/computed_torque.cpp src/control/controllers.cpp src/control/proposed.cpp src/control/trajectory.cpp
  src/analysis/analysis.cpp src/analysis/bounds.cpp src/analysis/certify.cpp src/analysis/certify_eval.cpp
  src/analysis/certify_norm.cpp src/analysis/conditions.cpp src/analysis/disturbance.cpp
  src/analysis/lemma.cpp src/analysis/lemma_exp.cpp src/analysis/local_search.cpp src/analysis/quasi_random.cpp src/analysis/search_space.cpp
  src/analysis/nominal.cpp
  src/sim/exported_controller.cpp src/sim/plant.cpp src/sim/recorder.cpp src/sim/simulation.cpp
  src/codegen/c_emitter.cpp src/codegen/dynamics_gen.cpp src/codegen/export.cpp src/codegen/export_readme.cpp
  src/codegen/export_header.cpp src/codegen/export_online.cpp src/codegen/export_write.cpp src/codegen/symbolic.cpp
  src/schema/encode.cpp
  src/studies/corner_runs.cpp src/studies/sweep_point.cpp src/studies/sweep_run.cpp src/studies/sweep_store.cpp
  src/studies/sweep_validate.cpp src/studies/synthesis.cpp src/studies/synthesis_inner.cpp
  src/studies/synthesis_spec.cpp src/studies/synthesis_verify.cpp src/studies/validation.cpp
  src/studies/synthesis_per_joint.cpp
  src/report/analysis_text.cpp src/report/export_text.cpp src/report/plot.cpp src/report/progress.cpp src/report/report_data.cpp
  src/report/report_markdown.cpp src/report/report_markdown_bounds.cpp src/report/report_markdown_sim.cpp src/report/report_plots.cpp
  src/report/simulation_text.cpp src/report/sweep_plots.cpp src/report/sweep_table.cpp src/report/synthesis_text.cpp
  src/report/table2.cpp src/report/validation_text.cpp)
add_library(cdcsynth_lib STATIC ${CDCSYNTH_LIB_SOURCES})
add_library(cdcsynth::cdcsynth ALIAS cdcsynth_lib)
if(CDCSYNTH_FUZZ)
  # Coverage instrumentation for libFuzzer where the fuzzers need it: the library here and
  # the fuzz targets below, not the tests or the CLI (12 % less compile time for a test batch,
  # measured with clang 14; the tests link the instrumented library as before).
  target_compile_options(cdcsynth_lib PRIVATE -fsanitize=fuzzer-no-link)
endif()
set_target_properties(cdcsynth_lib PROPERTIES OUTPUT_NAME cdcsynth EXPORT_NAME cdcsynth)
# The simulation's forward-dynamics kernel is scalar code on 3-vectors; GCC's
# vectorisation of it packs and unpacks more than it saves (measured: the 2 s paper3dof
# plant run takes about 25 % longer with it).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(src/dynamics/forward_kernel.cpp PROPERTIES COMPILE_OPTIONS "-fno-tree-vectorize")
endif()
# Interval arithmetic rounds to nearest and then steps outward (interval.hpp): a*b+c must
# not be contracted into one fma across that step.
set_source_files_properties(src/dynamics/interval_algorithms.cpp src/analysis/certify.cpp
  src/analysis/certify_eval.cpp src/analysis/certify_norm.cpp src/analysis/lemma_exp.cpp tests/interval_test.cpp
  tests/certify_eval_test.cpp tests/certify_test.cpp bench/certify_bench.cpp
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# Precompiled standard, Eigen and JSON headers: parsing them is about half of a file's
# compile time (measured: -fsyntax-only against -O3), and CI builds the tree twice. Off with
# -DCDCSYNTH_PCH=OFF. The interval files are compiled without it (-ffp-contract=off must hold
# for everything they instantiate).
option(CDCSYNTH_PCH "Precompile the heavy library headers" ON)
set(CDCSYNTH_PCH_HEADERS <Eigen/Core> <Eigen/Dense> <nlohmann/json.hpp> <algorithm> <functional>
  <map> <memory> <sstream> <string> <vector>)
if(CDCSYNTH_PCH)
  target_precompile_headers(cdcsynth_lib PRIVATE ${CDCSYNTH_PCH_HEADERS})
  set_source_files_properties(src/dynamics/interval_algorithms.cpp src/analysis/certify.cpp
    src/analysis/certify_eval.cpp src/analysis/certify_norm.cpp src/analysis/lemma_exp.cpp src/dynamics/forward_kernel.cpp
    tests/interval_test.cpp tests/certify_eval_test.cpp tests/certify_test.cpp
    PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
endif()
target_include_directories(cdcsynth_lib PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_include_directories(cdcsynth_lib SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
# The public headers hold Eigen members, so the instruction set and Eigen's alignment are
# part of the library's ABI: a program that links it is compiled with the same -march
# (measured: a consumer built for plain x86-64 against a -march=native library aborts in
# free()). EIGEN_MAX_ALIGN_BYTES=16 is no longer needed for the DART baseline (no Eigen type
# crosses into it, bench/baseline/dart_puma.hpp); it is kept because every speed figure in
# the README was measured with it.
target_compile_definitions(cdcsynth_lib PUBLIC EIGEN_MAX_ALIGN_BYTES=16
  PRIVATE CDCSYNTH_VERSION="${PROJECT_VERSION}")
if(CDCSYNTH_NATIVE)
  target_compile_options(cdcsynth_lib INTERFACE -march=native)
endif()
target_link_libraries(cdcsynth_lib PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE NLopt::nlopt PkgConfig::IPOPT yaml-cpp ${urdfdom_LIBRARIES}
  PkgConfig::TINYXML PkgConfig::CONSOLE_BRIDGE ${CMAKE_DL_LIBS})

add_executable(cdcsynth src/cli/cmd_analyze.cpp src/cli/cmd_dynamics.cpp src/cli/cmd_export.cpp src/cli/cmd_merge.cpp
  src/cli/cmd_report.cpp src/cli/cmd_simulate.cpp src/cli/cmd_sweep.cpp src/cli/cmd_synth.cpp src/cli/main.cpp
  src/cli/options.cpp)
target_compile_definitions(cdcsynth PRIVATE CDCSYNTH_VERSION="${PROJECT_VERSION}")
target_link_libraries(cdcsynth PRIVATE cdcsynth_lib Boost::program_options)
if(CDCSYNTH_PCH)
  # 20-25 % less user time per command file (measured with g++ 12 on cmd_analyze.cpp and
  # cmd_sweep.cpp against the library's header). Its own: the library's is compiled with
  # definitions of its private dependencies (HAVE_CSTDDEF), so g++ would not use it here.
  target_precompile_headers(cdcsynth PRIVATE ${CDCSYNTH_PCH_HEADERS} <boost/program_options.hpp>)
endif()
if(CDCSYNTH_FUZZ)
  # One target per tests/fuzz/fuzz_*.cpp; the CLI's option parsing (src/cli/options.cpp) is
  # linked into the one that fuzzes it.
  foreach(name fuzz_spec fuzz_urdf fuzz_sweep_store fuzz_cli_args)
    add_executable(${name} tests/fuzz/${name}.cpp)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer-no-link)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${name} PRIVATE cdcsynth_lib Boost::program_options)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src/cli ${PROJECT_SOURCE_DIR}/src/studies)
    target_compile_definitions(${name} PRIVATE CDCSYNTH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
  target_sources(fuzz_cli_args PRIVATE src/cli/options.cpp)
endif()

# `cmake --install build --prefix P` installs the tool, the library and its headers, and a
# package so that another CMake project can `find_package(cdcsynth)` and link
# `cdcsynth::cdcsynth` (tests/install/ builds such a project).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS cdcsynth RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS cdcsynth_lib EXPORT cdcsynthTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/cdcsynth DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT cdcsynthTargets NAMESPACE cdcsynth:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cdcsynth)
configure_package_config_file(cmake/cdcsynthConfig.cmake.in ${PROJECT_BINARY_DIR}/cdcsynthConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cdcsynth)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cdcsynthConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cdcsynthConfig.cmake ${PROJECT_BINARY_DIR}/cdcsynthConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cdcsynth)

if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_executable(cdcsynth_tests
    tests/test_util.cpp tests/algorithms_test.cpp tests/analysis_cli_test.cpp tests/autodiff_test.cpp
    tests/bounds_test.cpp tests/certify_eval_test.cpp tests/certify_test.cpp tests/conditions_test.cpp
    tests/controllers_test.cpp tests/forward_kernel_test.cpp
    tests/independent_paper3dof_test.cpp tests/interval_test.cpp tests/json_schema_test.cpp tests/layering_test.cpp tests/lemma_test.cpp
    tests/report_test.cpp tests/robot_test.cpp tests/robustness_cli_test.cpp tests/robustness_test.cpp tests/simulate_cli_test.cpp tests/simulation_test.cpp
    tests/spec_test.cpp tests/sweep_foreign_test.cpp tests/sweep_kill_test.cpp tests/sweep_test.cpp tests/synth_cli_test.cpp
    tests/synthesis_test.cpp tests/trajectory_test.cpp tests/urdf_test.cpp tests/urdf_dynamics_test.cpp
    tests/drive_train_test.cpp tests/saturation_test.cpp tests/export_dynamics_test.cpp tests/export_generate_test.cpp tests/export_sil_test.cpp
    tests/nominal_test.cpp tests/robot_input_test.cpp tests/synthesis_per_joint_test.cpp tests/certified_outputs_test.cpp)
  target_link_libraries(cdcsynth_tests PRIVATE cdcsynth_lib GTest::gtest_main)
  # The test files are compiled a few at a time in one translation unit (a unity build): they
  # share gtest, Eigen and the JSON templates, and compiling those once per batch instead of
  # once per file is the largest saving in the build (measured with g++ 12, user time: four test
  # files 20.3 s apart, 9.2 s together; a precompiled header saved nothing there, so the tests
  # have none). So no two test files may define the same name at namespace scope (shared helpers
  # live in tests/test_util.hpp). Off with -DCDCSYNTH_UNITY_TESTS=OFF. The interval tests keep
  # their own -ffp-contract=off translation units.
  option(CDCSYNTH_UNITY_TESTS "Compile the test files in unity batches" ON)
  if(CDCSYNTH_UNITY_TESTS)
    set_target_properties(cdcsynth_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
    set_source_files_properties(tests/interval_test.cpp tests/certify_eval_test.cpp tests/certify_test.cpp
      PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  endif()
  target_compile_definitions(cdcsynth_tests PRIVATE
    CDCSYNTH_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CDCSYNTH_EXE="$<TARGET_FILE:cdcsynth>")
  add_dependencies(cdcsynth_tests cdcsynth)
  include(GoogleTest)
  gtest_discover_tests(cdcsynth_tests WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 60)
  # Install into a temporary prefix and build a separate project against the package.
  add_test(NAME Install.FindPackageFromAnotherProject
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
            -P ${PROJECT_SOURCE_DIR}/tests/install/run.cmake)
endif()

find_package(benchmark)
if(benchmark_FOUND)
  foreach(name analysis_bench certify_bench dynamics_bench simulation_bench synthesis_bench)
    add_executable(${name} bench/${name}.cpp)
    target_link_libraries(${name} PRIVATE cdcsynth_lib benchmark::benchmark)
    target_compile_definitions(${name} PRIVATE CDCSYNTH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
endif()

# Optional baseline for bench/dynamics_bench.cpp: DART 6 (Debian's libdart-dev), not
# needed to build or test cdcsynth.
find_package(DART 6 QUIET CONFIG)
if(DART_FOUND AND TARGET dynamics_bench)
  # DART's side is compiled for generic x86-64 like the Debian library (see dart_puma.hpp).
  target_sources(dynamics_bench PRIVATE ${PROJECT_SOURCE_DIR}/bench/baseline/dart_puma.cpp)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/bench/baseline/dart_puma.cpp PROPERTIES
    COMPILE_OPTIONS "-march=x86-64;-mtune=generic;-UEIGEN_MAX_ALIGN_BYTES")
  target_link_libraries(dynamics_bench PRIVATE dart)
  target_compile_definitions(dynamics_bench PRIVATE CDCSYNTH_HAVE_DART)
  message(STATUS "dynamics_bench: DART ${DART_VERSION} baseline enabled")
endif()

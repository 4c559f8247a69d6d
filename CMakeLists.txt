cmake_minimum_required(VERSION 3.20)
project(cdcsynth VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
option(CDCSYNTH_NATIVE "Tune for this machine's CPU (-march=native)" OFF)
if(CDCSYNTH_NATIVE)
  # Keep Eigen's alignment at 16 bytes so that our Eigen types stay ABI-compatible with
  # prebuilt libraries compiled for plain x86-64 (DART in bench/).
  add_compile_options(-march=native)
  add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=16)
  # GCC 12 warns falsely about AVX-512 code in Eigen: "__Y may be used uninitialized", and
  # "array subscript partly outside array bounds" for packets past a VecN's runtime size,
  # which Eigen never reads (the size is at most kMaxDof).
  add_compile_options(-Wno-maybe-uninitialized -Wno-array-bounds)
endif()
# Aggregates initialised with their leading members only (the rest default) are intended.
add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(urdfdom REQUIRED)
find_package(Boost REQUIRED COMPONENTS program_options)

# The library: every source under src/ except the command-line front end.
file(GLOB_RECURSE CDCSYNTH_LIB_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/src/model/*.cpp ${CMAKE_SOURCE_DIR}/src/dynamics/*.cpp
  ${CMAKE_SOURCE_DIR}/src/analysis/*.cpp ${CMAKE_SOURCE_DIR}/src/control/*.cpp
  ${CMAKE_SOURCE_DIR}/src/sim/*.cpp ${CMAKE_SOURCE_DIR}/src/report/*.cpp)
add_library(cdcsynth_lib STATIC ${CDCSYNTH_LIB_SOURCES})
# The simulation's forward-dynamics kernel is scalar code on 3-vectors; GCC's
# vectorisation of it packs and unpacks more than it saves (measured: the 2 s paper3dof
# plant run takes about 25 % longer with it).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(${CMAKE_SOURCE_DIR}/src/dynamics/forward_kernel.cpp
    PROPERTIES COMPILE_OPTIONS "-fno-tree-vectorize")
endif()
# Interval arithmetic rounds to nearest and then steps outward (interval.hpp): a*b+c must
# not be contracted into one fma across that step.
file(GLOB CDCSYNTH_INTERVAL_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/src/dynamics/interval*.cpp ${CMAKE_SOURCE_DIR}/src/analysis/certify*.cpp
  ${CMAKE_SOURCE_DIR}/tests/interval*.cpp ${CMAKE_SOURCE_DIR}/tests/certify*.cpp
  ${CMAKE_SOURCE_DIR}/bench/certify*.cpp)
set_source_files_properties(${CDCSYNTH_INTERVAL_SOURCES} PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
target_include_directories(cdcsynth_lib PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_include_directories(cdcsynth_lib SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_compile_definitions(cdcsynth_lib PUBLIC CDCSYNTH_VERSION="${PROJECT_VERSION}")
target_link_libraries(cdcsynth_lib PUBLIC Eigen3::Eigen
  PRIVATE NLopt::nlopt PkgConfig::IPOPT yaml-cpp nlohmann_json::nlohmann_json ${urdfdom_LIBRARIES})

file(GLOB_RECURSE CDCSYNTH_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.cpp)
add_executable(cdcsynth ${CDCSYNTH_CLI_SOURCES})
target_link_libraries(cdcsynth PRIVATE cdcsynth_lib Boost::program_options nlohmann_json::nlohmann_json)

enable_testing()
find_package(GTest)
if(GTest_FOUND)
  file(GLOB CDCSYNTH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
  add_executable(cdcsynth_tests ${CDCSYNTH_TEST_SOURCES})
  target_link_libraries(cdcsynth_tests PRIVATE cdcsynth_lib GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(cdcsynth_tests PRIVATE
    CDCSYNTH_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CDCSYNTH_EXE="$<TARGET_FILE:cdcsynth>")
  add_dependencies(cdcsynth_tests cdcsynth)
  include(GoogleTest)
  gtest_discover_tests(cdcsynth_tests WORKING_DIRECTORY ${CMAKE_BINARY_DIR} DISCOVERY_TIMEOUT 60)
endif()

find_package(benchmark)
if(benchmark_FOUND)
  file(GLOB CDCSYNTH_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
  foreach(src ${CDCSYNTH_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE cdcsynth_lib benchmark::benchmark)
    target_compile_definitions(${name} PRIVATE CDCSYNTH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  endforeach()
endif()

# Optional baseline for bench/dynamics_bench.cpp: DART 6 (Debian's libdart-dev), not
# needed to build or test cdcsynth.
find_package(DART 6 QUIET CONFIG)
if(DART_FOUND AND TARGET dynamics_bench)
  # DART's side is compiled for generic x86-64 like the Debian library (see dart_puma.hpp).
  target_sources(dynamics_bench PRIVATE ${CMAKE_SOURCE_DIR}/bench/baseline/dart_puma.cpp)
  set_source_files_properties(${CMAKE_SOURCE_DIR}/bench/baseline/dart_puma.cpp PROPERTIES
    COMPILE_OPTIONS "-march=x86-64;-mtune=generic;-UEIGEN_MAX_ALIGN_BYTES")
  target_link_libraries(dynamics_bench PRIVATE dart)
  target_compile_definitions(dynamics_bench PRIVATE CDCSYNTH_HAVE_DART)
  message(STATUS "dynamics_bench: DART ${DART_VERSION} baseline enabled")
endif()

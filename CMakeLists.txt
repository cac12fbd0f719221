cmake_minimum_required(VERSION 3.25)
project(tetherplan VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Only the C API is exported from libtetherplan.so (TP_API marks it).
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_C_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TETHERPLAN_BUILD_TESTS "Build the C++ and C tests" ON)
# TETHERPLAN_BUILD_BENCH is the former name of TETHERPLAN_BUILD_BENCHMARKS: a -D of it still sets
# the new option (and is then dropped from the cache, so that it never shadows a later -D).
if(DEFINED TETHERPLAN_BUILD_BENCH)
  set(TETHERPLAN_BUILD_BENCHMARKS ${TETHERPLAN_BUILD_BENCH} CACHE BOOL
      "Build the Google Benchmark programs" FORCE)
  unset(TETHERPLAN_BUILD_BENCH CACHE)
endif()
option(TETHERPLAN_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)
find_package(assimp REQUIRED)
find_package(NLopt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(ompl REQUIRED)

# Debian's OMPL_LIBRARIES names boost .so files that libompl-dev does not pull in;
# the core only needs libompl itself (boost comes in transitively through it).
find_library(TETHERPLAN_OMPL_LIBRARY NAMES ompl HINTS ${OMPL_LIBRARY_DIRS} REQUIRED)

option(TETHERPLAN_WERROR "Treat compiler warnings as errors (CI builds)" OFF)
set(TETHERPLAN_SANITIZE "" CACHE STRING
    "Sanitizers for every target: empty, address,undefined, or thread")

option(TETHERPLAN_FUZZ "Build the libFuzzer targets tests/fuzz/fuzz_*.cpp (clang only)" OFF)

add_compile_options(-Wall -Wextra -Wshadow -Wpedantic)
if(TETHERPLAN_WERROR)
  add_compile_options(-Werror)
endif()
if(TETHERPLAN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TETHERPLAN_FUZZ needs clang (libFuzzer): configure with the 'fuzz' "
            "preset or -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(TETHERPLAN_SANITIZE)
    message(FATAL_ERROR "TETHERPLAN_FUZZ brings its own sanitizers: leave TETHERPLAN_SANITIZE empty")
  endif()
  # Every target is instrumented for coverage and checked by ASan + UBSan; only the fuzz
  # programs link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TETHERPLAN_SANITIZE)
  add_compile_options(-fsanitize=${TETHERPLAN_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${TETHERPLAN_SANITIZE})
endif()

# ---- core: the C++17 library (static, linked into the C ABI and the tests) ----
file(GLOB_RECURSE TETHERPLAN_CORE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/core/*.cpp)
add_library(tetherplan_core STATIC ${TETHERPLAN_CORE_SOURCES})
# The nearest-neighbour loops vectorise only without errno for std::sqrt and, for the leaves'
# bounds (several selects per iteration), without trapping math: neither changes a result (IEEE
# rounding stays; no traps are enabled anywhere).
set_source_files_properties(${PROJECT_SOURCE_DIR}/core/planning/flat_nearest.cpp
                            PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
target_include_directories(tetherplan_core PUBLIC ${PROJECT_SOURCE_DIR})
# Dependencies' headers are not ours to warn about.
target_include_directories(tetherplan_core SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS})
target_link_libraries(tetherplan_core PUBLIC Eigen3::Eigen fcl assimp::assimp NLopt::nlopt
                      yaml-cpp ${TETHERPLAN_OMPL_LIBRARY})
target_compile_definitions(tetherplan_core PUBLIC
  TETHERPLAN_VERSION_STRING="${PROJECT_VERSION}")

# ---- capi: libtetherplan.so, the only exported surface ----
file(GLOB TETHERPLAN_CAPI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/capi/*.cpp)
add_library(tetherplan SHARED ${TETHERPLAN_CAPI_SOURCES})
target_link_libraries(tetherplan PRIVATE tetherplan_core)
# Its users see the C header only: the core's dependencies (Eigen, OMPL, FCL, ...) stay private.
# (installed: the include directory, set by install(TARGETS) at the end).
target_include_directories(tetherplan PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/capi>)
target_compile_definitions(tetherplan PRIVATE TP_BUILDING_LIBRARY)
set_target_properties(tetherplan PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_options(tetherplan PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined
  -Wl,--version-script=${PROJECT_SOURCE_DIR}/capi/exports.map)
set_target_properties(tetherplan PROPERTIES LINK_DEPENDS ${PROJECT_SOURCE_DIR}/capi/exports.map)

if(TETHERPLAN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One gtest program per concept: tests/core/<layer>/test_<concept>.cpp.
  file(GLOB_RECURSE TETHERPLAN_CORE_TESTS CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/tests/core/test_*.cpp)
  foreach(test_source ${TETHERPLAN_CORE_TESTS})
    get_filename_component(test_name ${test_source} NAME_WE)
    add_executable(${test_name} ${test_source})
    target_link_libraries(${test_name} PRIVATE tetherplan_core GTest::gtest_main)
    gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60)
  endforeach()
  # The C ABI tests: one in C99 (the header must compile as C), one in C++.
  file(GLOB TETHERPLAN_CAPI_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/capi/test_*.c
       ${PROJECT_SOURCE_DIR}/tests/capi/test_*.cpp)
  foreach(test_source ${TETHERPLAN_CAPI_TESTS})
    get_filename_component(test_name ${test_source} NAME_WE)
    get_filename_component(test_ext ${test_source} EXT)
    add_executable(${test_name} ${test_source})
    target_link_libraries(${test_name} PRIVATE tetherplan)
    if(test_ext STREQUAL ".c")
      set_target_properties(${test_name} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
      target_link_libraries(${test_name} PRIVATE m)
      add_test(NAME ${test_name} COMMAND ${test_name})
    else()
      target_link_libraries(${test_name} PRIVATE GTest::gtest_main)
      gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
endif()

# One fuzz target per input format: tests/fuzz/fuzz_<format>.cpp. With TETHERPLAN_FUZZ a
# libFuzzer program (scripts/fuzz.sh); in every test build a replay of its seeds and of the
# reproducers of past findings (tests/fuzz/corpus/<target>/, and the shipped scenarios' YAML or
# meshes), ctest fuzz_<target>_corpus.
file(GLOB TETHERPLAN_FUZZERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_*.cpp)
file(GLOB TETHERPLAN_FUZZ_SEEDS_fuzz_scenario_yaml CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/scenarios/*/scenario.yaml)
file(GLOB TETHERPLAN_FUZZ_SEEDS_fuzz_mesh CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*/*.stl)
foreach(fuzz_source ${TETHERPLAN_FUZZERS})
  get_filename_component(fuzz_name ${fuzz_source} NAME_WE)
  if(TETHERPLAN_FUZZ)
    add_executable(${fuzz_name} ${fuzz_source})
    target_link_options(${fuzz_name} PRIVATE -fsanitize=fuzzer)
  elseif(TETHERPLAN_BUILD_TESTS)
    add_executable(${fuzz_name} ${fuzz_source} ${PROJECT_SOURCE_DIR}/tests/fuzz/replay_main.cpp)
    add_test(NAME ${fuzz_name}_corpus COMMAND ${fuzz_name}
             ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/${fuzz_name}
             ${TETHERPLAN_FUZZ_SEEDS_${fuzz_name}})
  else()
    continue()
  endif()
  target_link_libraries(${fuzz_name} PRIVATE tetherplan_core)
  target_compile_definitions(${fuzz_name} PRIVATE TETHERPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

if(TETHERPLAN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB TETHERPLAN_BENCHES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/bench_*.cpp)
  foreach(bench_source ${TETHERPLAN_BENCHES})
    get_filename_component(bench_name ${bench_source} NAME_WE)
    add_executable(${bench_name} ${bench_source})
    target_link_libraries(${bench_name} PRIVATE tetherplan_core benchmark::benchmark)
  endforeach()
endif()

# ---- one version (issue #8): project(VERSION) above is the source. The C header's TP_VERSION_*
# macros and the Python package's __version__ are written out for their users; configuring checks
# that they say the same, and re-runs when either file changes.
set(TETHERPLAN_VERSION_FILES ${PROJECT_SOURCE_DIR}/capi/tetherplan.h
    ${PROJECT_SOURCE_DIR}/python/tetherplan/_version.py)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${TETHERPLAN_VERSION_FILES})
set(tetherplan_header_version "")
foreach(part MAJOR MINOR PATCH)
  file(STRINGS ${PROJECT_SOURCE_DIR}/capi/tetherplan.h line
       REGEX "^#define TP_VERSION_${part} +[0-9]+ *$")
  string(REGEX REPLACE "^#define TP_VERSION_${part} +([0-9]+) *$" "\\1" value "${line}")
  list(APPEND tetherplan_header_version "${value}")
endforeach()
list(JOIN tetherplan_header_version "." tetherplan_header_version)
file(STRINGS ${PROJECT_SOURCE_DIR}/python/tetherplan/_version.py line
     REGEX "^__version__ = \"[0-9.]+\"$")
string(REGEX REPLACE "^__version__ = \"([0-9.]+)\"$" "\\1" tetherplan_python_version "${line}")
if(NOT tetherplan_header_version STREQUAL PROJECT_VERSION
   OR NOT tetherplan_python_version STREQUAL PROJECT_VERSION)
  message(FATAL_ERROR "version mismatch: project(VERSION ${PROJECT_VERSION}) in CMakeLists.txt, "
          "TP_VERSION_* ${tetherplan_header_version} in capi/tetherplan.h, __version__ "
          "'${tetherplan_python_version}' in python/tetherplan/_version.py: make them equal")
endif()

# ---- install and export (issue #11) ----
# `cmake --install build --prefix P` installs the C header, libtetherplan.so (SONAME
# libtetherplan.so.<major>, the version from project(VERSION) above), the CMake package
# (find_package(tetherplan) -> tetherplan::tetherplan) and tetherplan.pc. Consumers get the C
# header and the library only: the core and its dependencies are linked into the library.
# Components: "runtime" (the library), "development" (header, namelink, CMake package,
# pkg-config file), "python" (the library inside the Python package: pip install, see
# pyproject.toml).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(TETHERPLAN_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/tetherplan)
if(SKBUILD)
  # A wheel holds files, not symlinks: one copy named as lowlevel.py looks for it.
  install(FILES $<TARGET_FILE:tetherplan> DESTINATION tetherplan RENAME libtetherplan.so
          COMPONENT python)
else()
  install(TARGETS tetherplan EXPORT tetherplanTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime
                  NAMELINK_COMPONENT development
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES ${PROJECT_SOURCE_DIR}/capi/tetherplan.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          COMPONENT development)
  install(EXPORT tetherplanTargets NAMESPACE tetherplan:: DESTINATION ${TETHERPLAN_CMAKE_DIR}
          COMPONENT development)
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/tetherplanConfig.cmake.in
    ${PROJECT_BINARY_DIR}/tetherplanConfig.cmake INSTALL_DESTINATION ${TETHERPLAN_CMAKE_DIR})
  # The ABI only grows within a major version (the SONAME's).
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/tetherplanConfigVersion.cmake
    COMPATIBILITY SameMajorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/tetherplanConfig.cmake
          ${PROJECT_BINARY_DIR}/tetherplanConfigVersion.cmake
          DESTINATION ${TETHERPLAN_CMAKE_DIR} COMPONENT development)
  # Relocatable: paths relative to the .pc file, so `--prefix` at install time is honoured.
  if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
    set(TETHERPLAN_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
  else()
    file(RELATIVE_PATH TETHERPLAN_PC_PREFIX /root/${CMAKE_INSTALL_LIBDIR}/pkgconfig /root)
    string(REGEX REPLACE "/$" "" TETHERPLAN_PC_PREFIX "${TETHERPLAN_PC_PREFIX}")
    set(TETHERPLAN_PC_PREFIX "\${pcfiledir}/${TETHERPLAN_PC_PREFIX}")
  endif()
  configure_file(${PROJECT_SOURCE_DIR}/cmake/tetherplan.pc.in ${PROJECT_BINARY_DIR}/tetherplan.pc
                 @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/tetherplan.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
          COMPONENT development)
endif()

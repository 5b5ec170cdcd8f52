cmake_minimum_required(VERSION 3.22)
# The version's one source (the CLI's --version, the library's config file, the .deb, the Python
# package: setup.py reads the same file).
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/VERSION APX_VERSION LIMIT_COUNT 1)
project(apx VERSION ${APX_VERSION} LANGUAGES CXX)
include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The tests build by default; CGAL's CMake files declare this option OFF, so it is declared here
# first (`-DBUILD_TESTING=OFF` skips them).
option(BUILD_TESTING "Build the tests (tests/)" ON)
# Sanitizer builds (tools/sanitize.sh): "address" is AddressSanitizer with UndefinedBehaviorSanitizer
# (and LeakSanitizer), "thread" ThreadSanitizer; every report is fatal. Their own build folders,
# without the Python module (it would replace the one python/apx/ imports, and a sanitized
# shared object needs a sanitized interpreter).
set(APX_SANITIZE "" CACHE STRING "address (ASan+UBSan) or thread (TSan); empty: none")
option(APX_PYTHON "Build the Python module apx._apx into python/apx/" ON)
if(APX_SANITIZE STREQUAL "address")
  set(APX_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
elseif(APX_SANITIZE STREQUAL "thread")
  set(APX_SANITIZER_FLAGS -fsanitize=thread -fno-omit-frame-pointer)
elseif(NOT APX_SANITIZE STREQUAL "")
  message(FATAL_ERROR "APX_SANITIZE must be address, thread or empty, not '${APX_SANITIZE}'")
endif()
# libFuzzer harnesses (tests/fuzz/, clang only): every file gets the fuzzer's coverage
# instrumentation; the same build runs the unit and CLI tests under the sanitizers.
option(APX_FUZZ "Build the libFuzzer harnesses (clang, with APX_SANITIZE=address)" OFF)
set(APX_FUZZ_CI_RUNS 5000 CACHE STRING "ctest's fixed-seed run of each harness, inputs (a count: the same on every machine)")
if(APX_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "APX_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  list(APPEND APX_SANITIZER_FLAGS -fsanitize=fuzzer-no-link)
endif()
if(APX_SANITIZER_FLAGS)
  add_compile_options(${APX_SANITIZER_FLAGS} -g)
  add_link_options(${APX_SANITIZER_FLAGS})
  set(APX_PYTHON OFF)
endif()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Catch2 2 REQUIRED)
find_package(CGAL REQUIRED)
find_library(GMP_LIB gmp REQUIRED)
find_library(MPFR_LIB mpfr REQUIRED)
find_library(MPFI_LIB mpfi REQUIRED)
# MPI (Open MPI: libopenmpi-dev) is optional: with it, bounds mode's inductions run over mpirun's
# ranks (include/apx/runtime/ranks.hpp); without it, or with -DAPX_MPI=OFF, apx is one process. The
# sanitizer builds leave it out (Open MPI's own allocations would be reported as leaks).
if(APX_SANITIZER_FLAGS)
  set(APX_MPI_DEFAULT OFF)
else()
  set(APX_MPI_DEFAULT ON)
endif()
option(APX_MPI "Distribute bounds mode over MPI ranks when MPI is found" ${APX_MPI_DEFAULT})
if(APX_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
set(APX_HAVE_MPI OFF)
if(APX_MPI AND MPI_CXX_FOUND)
  set(APX_HAVE_MPI ON)
endif()
message(STATUS "apx: MPI ranks ${APX_HAVE_MPI}")

# The library. Where things live: src/numbers/ (the arithmetic: enclosures, MPFI, double
# intervals, directed rounding), src/engine/ (the enumeration's run context and strategies,
# bounds mode, evaluate(), the work estimate), the rest of src/ (models, policies, claims,
# sampling, training, the optimum, the grid world).
#
# The certified code (intervals, MPFI, directed rounding: src/numbers/ but for the rationals, the exact and interval
# instantiations of the enumeration, bounds mode) is the only part that includes CGAL, and the only
# part compiled with -frounding-math (CGAL's usage requirement: the optimiser must not assume
# rounding to nearest there). Everything else (the uncertified double enumeration, the sampler,
# the JSON reader, models, policies, the CLI) is compiled without it: CGAL is linked PRIVATE to these object libraries only, so
# its compile options go nowhere else.
add_library(apxcertified OBJECT src/numbers/directed.cpp src/numbers/enclosure.cpp src/numbers/interval.cpp src/numbers/log.cpp
  src/numbers/mpfi.cpp
  src/engine/enumeration/run_exact.cpp src/engine/enumeration/run_interval.cpp src/engine/enumeration/run_mpfi.cpp
  src/engine/optimum/bounds.cpp src/engine/bounds/policy.cpp)
target_include_directories(apxcertified PUBLIC include)
target_link_libraries(apxcertified PUBLIC nlohmann_json::nlohmann_json PRIVATE CGAL::CGAL)
target_compile_options(apxcertified PRIVATE -Wall -Wextra -frounding-math)
set_target_properties(apxcertified PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The library's own sources compile once, into apxobjects; the static apxcore (the CLI, the tests,
# the Python module) and the installed shared libapx (apx::apx, for other projects) link them.
add_library(apxobjects OBJECT
  src/common/error.cpp src/common/options.cpp src/common/files.cpp src/numbers/rational.cpp src/common/json_input.cpp src/model/model.cpp src/model/policy.cpp src/claims/random_model.cpp
  src/claims/claims.cpp src/claims/check_values.cpp src/sampling/sampler.cpp src/sampling/posterior_filter.cpp src/model/gridworld.cpp src/sampling/training.cpp src/engine/optimum/exact.cpp src/runtime/projection.cpp src/runtime/run_control.cpp
  src/runtime/ranks.cpp src/engine/plan/evaluate.cpp src/engine/plan/auto_run.cpp src/engine/plan/work.cpp src/engine/enumeration/run_double.cpp src/engine/bounds/level_file.cpp src/engine/bounds/future_classes.cpp
  src/sampling/trajectory.cpp src/model/importers/observe_act.cpp src/model/importers/cassandra.cpp src/model/importers/drn.cpp src/model/export/drn_chain.cpp)
# the version header (apx/version.hpp), generated from VERSION into the build folder
configure_file(include/apx/version.hpp.in ${PROJECT_BINARY_DIR}/generated/apx/version.hpp @ONLY)
target_include_directories(apxobjects PUBLIC include ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(apxobjects PUBLIC nlohmann_json::nlohmann_json)
target_compile_options(apxobjects PRIVATE -Wall -Wextra)
if(APX_HAVE_MPI)
  set_source_files_properties(src/runtime/ranks.cpp PROPERTIES COMPILE_DEFINITIONS APX_HAVE_MPI)
  target_link_libraries(apxobjects PRIVATE MPI::MPI_CXX)
endif()
# position-independent: the Python module and libapx are shared objects
set_target_properties(apxobjects PROPERTIES POSITION_INDEPENDENT_CODE ON)
set(APX_LINK_LIBRARIES ${MPFI_LIB} ${MPFR_LIB} ${GMP_LIB} Threads::Threads)
add_library(apxcore STATIC $<TARGET_OBJECTS:apxobjects> $<TARGET_OBJECTS:apxcertified>)
target_include_directories(apxcore PUBLIC include ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(apxcore PUBLIC nlohmann_json::nlohmann_json ${APX_LINK_LIBRARIES})
if(APX_HAVE_MPI)
  target_link_libraries(apxcore PUBLIC MPI::MPI_CXX)
endif()
set_target_properties(apxcore PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The claim catalogue: one file per claim id, registered by static objects, so OBJECT libraries
# (a static archive would drop them). P1's linear program is solved by CGAL: that file alone
# links CGAL (and gets its rounding flag).
file(GLOB APX_PROOFS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/proofs/*.cpp)
list(REMOVE_ITEM APX_PROOFS ${CMAKE_CURRENT_SOURCE_DIR}/proofs/P1.cpp)
add_library(apxproofs_lp OBJECT proofs/P1.cpp)
target_link_libraries(apxproofs_lp PRIVATE apxcore CGAL::CGAL)
target_compile_options(apxproofs_lp PRIVATE -Wall -Wextra)
add_library(apxproofs OBJECT ${APX_PROOFS})
target_link_libraries(apxproofs PUBLIC apxcore Eigen3::Eigen)
target_compile_options(apxproofs PRIVATE -Wall -Wextra)
set_target_properties(apxproofs apxproofs_lp PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(apx src/cli/main.cpp src/cli/exact.cpp src/cli/prob.cpp src/cli/bench.cpp src/cli/output.cpp src/cli/verify.cpp src/cli/check_values.cpp src/cli/crosscheck.cpp src/cli/sample.cpp src/cli/gridworld.cpp src/cli/train.cpp src/cli/optimize.cpp src/cli/gap.cpp src/cli/crosscheck_run.cpp src/cli/beliefs.cpp src/cli/import.cpp src/cli/export.cpp src/cli/checkpoint.cpp src/cli/options.cpp src/cli/manual.cpp)
target_link_libraries(apx PRIVATE apxcore apxproofs apxproofs_lp CLI11::CLI11 Eigen3::Eigen)
target_compile_options(apx PRIVATE -Wall -Wextra)

# What installs (docs/install.md): not in the sanitizer builds, which install nothing.
if(NOT APX_SANITIZER_FLAGS)
# The installed library (install/, below): the same objects as one shared object, its headers
# under include/apx/. Its interface names the system libraries by name, so that the installed
# config file holds no path of this machine.
add_library(apxshared SHARED $<TARGET_OBJECTS:apxobjects> $<TARGET_OBJECTS:apxcertified>)
add_library(apx::apx ALIAS apxshared)
set_target_properties(apxshared PROPERTIES OUTPUT_NAME apx EXPORT_NAME apx VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_include_directories(apxshared PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                           $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(apxshared PUBLIC nlohmann_json::nlohmann_json Threads::Threads
                      $<BUILD_INTERFACE:${MPFI_LIB}> $<BUILD_INTERFACE:${MPFR_LIB}> $<BUILD_INTERFACE:${GMP_LIB}>
                      $<INSTALL_INTERFACE:mpfi> $<INSTALL_INTERFACE:mpfr> $<INSTALL_INTERFACE:gmp>)
if(APX_HAVE_MPI)
  target_link_libraries(apxshared PRIVATE MPI::MPI_CXX)
endif()

# The man pages and the bash completion, written by apx itself from its CLI declarations.
add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/man/apx.1 ${PROJECT_BINARY_DIR}/completion/apx
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/man ${PROJECT_BINARY_DIR}/completion
  COMMAND apx man --write-all ${PROJECT_BINARY_DIR}/man
  COMMAND apx completion bash > ${PROJECT_BINARY_DIR}/completion/apx
  DEPENDS apx VERBATIM)
add_custom_target(apx_manual ALL DEPENDS ${PROJECT_BINARY_DIR}/man/apx.1 ${PROJECT_BINARY_DIR}/completion/apx)

# Installing (docs/install.md): `cmake --install build --prefix P` puts the CLI, libapx with its
# headers, the CMake package apx (find_package(apx CONFIG): the target apx::apx), the man pages and
# the bash completion under P; `cpack -G DEB` in build/ makes the .deb files of the same tree.
install(TARGETS apx RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(TARGETS apxshared EXPORT apxTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime NAMELINK_COMPONENT dev)
install(DIRECTORY include/apx DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev FILES_MATCHING PATTERN "*.hpp")
install(FILES ${PROJECT_BINARY_DIR}/generated/apx/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/apx COMPONENT dev)
install(DIRECTORY ${PROJECT_BINARY_DIR}/man/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT runtime)
install(FILES ${PROJECT_BINARY_DIR}/completion/apx DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
  COMPONENT runtime)
include(CMakePackageConfigHelpers)
set(APX_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/apx)
install(EXPORT apxTargets NAMESPACE apx:: DESTINATION ${APX_CMAKE_DIR} COMPONENT dev)
configure_package_config_file(cmake/apxConfig.cmake.in ${PROJECT_BINARY_DIR}/apxConfig.cmake INSTALL_DESTINATION ${APX_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/apxConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/apxConfig.cmake ${PROJECT_BINARY_DIR}/apxConfigVersion.cmake
  DESTINATION ${APX_CMAKE_DIR} COMPONENT dev)

# `cpack -G DEB`: apx (the CLI, libapx, man pages, completion; its dependencies from
# dpkg-shlibdeps) and apx-dev (headers and the CMake package; the -dev packages its headers include).
set(CPACK_PACKAGE_NAME apx)
set(CPACK_PACKAGE_VENDOR "apx")
set(CPACK_PACKAGE_CONTACT "apx maintainers <apx@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "certified entropy of the initial state for active perception in HMMs and POMDPs")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME apx)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_DEV_PACKAGE_NAME apx-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "apx (= ${PROJECT_VERSION}), nlohmann-json3-dev, libboost-dev, libgmp-dev, libmpfr-dev, libmpfi-dev, libcgal-dev")
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
include(CPack)
endif()

# The Python module apx._apx (pybind11-dev, python3-dev), built into build/python/apx/; `pip install .`
# (setup.py) builds it through this file and installs it with the package python/apx/ (docs/python.md).
# Debian's interpreter (the one python3-numpy and python3-pytest belong to), even where another
# python3 comes first on PATH.
if(APX_PYTHON)
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_apx python/module/module.cpp python/module/models.cpp python/module/exact.cpp python/module/checks.cpp
                     python/module/optimum.cpp python/module/sampling.cpp python/module/verify.cpp)
  target_link_libraries(_apx PRIVATE apxcore apxproofs apxproofs_lp)  # the claim catalogue for apx.verify
  target_compile_options(_apx PRIVATE -Wall -Wextra)
  set_target_properties(_apx PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/apx)
endif()

include(CTest)
# Tiers (tools/test.sh; docs/architecture.md lists every test with its tier and time), as LABELS:
#   fast      short; the default suite runs it in the plain build
#   slow      longer; the default suite runs it in the plain build
#   sanitize  the default suite runs it under ASan+UBSan too (tools/sanitize.sh), at APX_TEST_SCALE
#   long      only `tools/test.sh --all`
# Every test has a TIMEOUT (seconds, in the plain build; the sanitizer builds multiply it by
# APX_TIMEOUT_FACTOR), so a hang fails its test instead of the whole run.
set(APX_TIMEOUT_FACTOR 1 CACHE STRING "multiplies every test's TIMEOUT (the sanitizer builds run slower)")
function(apx_test_tier name labels timeout)
  math(EXPR scaled "${timeout} * ${APX_TIMEOUT_FACTOR}")
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT ${scaled})
endfunction()
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(APX_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# `cmake --build build --target bench`: the README's speed figures, on one and on two threads.
add_custom_target(bench
  COMMAND apx bench --threads 1
  COMMAND apx bench --threads 2
  DEPENDS apx
  USES_TERMINAL)

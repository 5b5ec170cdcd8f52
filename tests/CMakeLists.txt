# Every tests/test_*.cpp is part of one Catch2 binary; ctest runs it by tag so failures are named.
file(GLOB APX_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The tests of the arithmetic itself (tests/certified/) include CGAL: they alone get its
# rounding flag, like the certified code they test.
file(GLOB APX_CERTIFIED_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/certified/test_*.cpp)
add_library(apx_tests_certified OBJECT ${APX_CERTIFIED_TESTS})
target_link_libraries(apx_tests_certified PRIVATE apxcore Catch2::Catch2 CGAL::CGAL)
target_compile_definitions(apx_tests_certified PRIVATE APX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# the runner defines Catch's main (CATCH_CONFIG_RUNNER): never merged with the tests in a unity
# build (the sanitizer builds use one: tools/sanitizers/common.sh)
set_source_files_properties(test_main.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
add_executable(apx_tests ${APX_TEST_SOURCES} $<TARGET_OBJECTS:apx_tests_certified>)
target_link_libraries(apx_tests PRIVATE apxcore apxproofs apxproofs_lp Catch2::Catch2 Eigen3::Eigen)
target_compile_definitions(apx_tests PRIVATE APX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# the test files parse Catch2 and the heavy headers once per batch, in every build: about a
# minute less of the plain build (the library and the CLI build file by file there)
set_target_properties(apx_tests PROPERTIES UNITY_BUILD ON)

foreach(tag closed-form bruteforce modes arithmetic finite-difference inputs estimate claims gridworld training optimum bounds numbers score import export reliability tasks horizon)
  add_test(NAME unit-${tag} COMMAND apx_tests "[${tag}]")
  apx_test_tier(unit-${tag} "fast;sanitize" 300)
endforeach()
# hallway's brute force at file horizon 3 (about 10 s): too long for the fast tier and its sanitizer runs
add_test(NAME unit-import-slow COMMAND apx_tests "[import-slow]")
apx_test_tier(unit-import-slow slow 300)
# The command line by topic (tests/cli/TOPIC.sh, sharing tests/cli/common.sh): topic, tier, timeout.
foreach(entry errors:fast,sanitize:120 verify:fast:300 sample:fast,sanitize:60 auto:slow:600 optimize:fast:300
              bench:fast:120 readme:fast,sanitize:60 interrupt:fast,sanitize:60 gridworld:fast,sanitize:120
              bounds:fast,sanitize:120 trajectory:fast:300 misc:fast:300 import:fast,sanitize:120)
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 topic)
  list(GET parts 1 labels)
  list(GET parts 2 timeout)
  string(REPLACE "," ";" labels "${labels}")
  add_test(NAME cli-${topic} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/${topic}.sh $<TARGET_FILE:apx> ${PROJECT_SOURCE_DIR})
  apx_test_tier(cli-${topic} "${labels}" ${timeout})
endforeach()
# CGAL's rounding flag only on the certified code (the compile database, CMAKE_EXPORT_COMPILE_COMMANDS)
add_test(NAME build-flags COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/check_build_flags.py ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
apx_test_tier(build-flags fast 60)
add_test(NAME cli-writes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/write_test.sh $<TARGET_FILE:apx> ${PROJECT_SOURCE_DIR})
apx_test_tier(cli-writes "fast;sanitize" 120)
add_test(NAME cli-threads COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_threads_test.sh $<TARGET_FILE:apx> ${PROJECT_SOURCE_DIR})
apx_test_tier(cli-threads "fast;sanitize" 120)
# ThreadSanitizer's build (tools/sanitize.sh thread) runs the threaded unit tests as one test,
# from a binary of only the files that hold them (found by their tag), which builds in less time
if(APX_SANITIZE STREQUAL "thread")
  set(APX_THREAD_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_main.cpp)
  foreach(source ${APX_TEST_SOURCES})
    file(STRINGS ${source} tagged REGEX "\\[threads\\]")
    if(tagged)
      list(APPEND APX_THREAD_TEST_SOURCES ${source})
    endif()
  endforeach()
  list(REMOVE_DUPLICATES APX_THREAD_TEST_SOURCES)
  add_executable(apx_thread_tests ${APX_THREAD_TEST_SOURCES})
  target_link_libraries(apx_thread_tests PRIVATE apxcore apxproofs apxproofs_lp Catch2::Catch2 Eigen3::Eigen)
  target_compile_definitions(apx_thread_tests PRIVATE APX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME unit-threads COMMAND apx_thread_tests "[threads]")
  apx_test_tier(unit-threads "fast;sanitize" 300)
endif()
# the memory guards under ulimit -v (not under a sanitizer: its shadow memory exceeds any limit)
if(APX_SANITIZE STREQUAL "")
  add_test(NAME cli-memory COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/memory_test.sh $<TARGET_FILE:apx> ${PROJECT_SOURCE_DIR})
  apx_test_tier(cli-memory fast 120)
endif()
# The Python package's tests and the README's and docs/'s command blocks, against the plain
# build's module and binary (tools/build.sh puts them where these look)
if(APX_SANITIZE STREQUAL "" AND APX_PYTHON)
  # `pip install .` into build/venv (tools/install-python.sh, the README's one way), then pytest
  # against that installed package, never the source tree (conftest.py checks where apx is from);
  # `pip wheel .` checked for its contents and version
  set(APX_VENV ${PROJECT_BINARY_DIR}/venv)
  add_test(NAME python-install COMMAND bash ${PROJECT_SOURCE_DIR}/tools/install-python.sh ${APX_VENV} ${PROJECT_BINARY_DIR})
  set_tests_properties(python-install PROPERTIES FIXTURES_SETUP python_package RESOURCE_LOCK apx_build_folder)
  apx_test_tier(python-install fast 300)
  add_test(NAME python-wheel COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/wheel_test.sh ${APX_VENV} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(python-wheel PROPERTIES FIXTURES_REQUIRED python_package RESOURCE_LOCK apx_build_folder)
  apx_test_tier(python-wheel fast 300)
  add_test(NAME python COMMAND ${APX_VENV}/bin/python -m pytest -q ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python PROPERTIES FIXTURES_REQUIRED python_package ENVIRONMENT "APX_EXPECT_INSTALLED=${APX_VENV}")
  apx_test_tier(python fast 600)
  add_test(NAME readme-fast COMMAND bash ${PROJECT_SOURCE_DIR}/tools/readme-check.sh --fast)
  set_tests_properties(readme-fast PROPERTIES FIXTURES_REQUIRED python_package)
  apx_test_tier(readme-fast fast 600)
  add_test(NAME readme-all COMMAND bash ${PROJECT_SOURCE_DIR}/tools/readme-check.sh --all)
  apx_test_tier(readme-all long 7200)  # reruns the stored outputs of figures/regen/: about an hour of runs
endif()
add_test(NAME cli-resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/resume_test.sh $<TARGET_FILE:apx> ${PROJECT_SOURCE_DIR})
apx_test_tier(cli-resume slow 900)
# bounds mode and the optimum over MPI ranks (mpirun -np 2 and 3) against one process, bit for bit
if(APX_HAVE_MPI)
  add_test(NAME mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_test.sh $<TARGET_FILE:apx> ${PROJECT_SOURCE_DIR})
  # its oversubscribed ranks would starve the timed CLI tests beside it
  set_tests_properties(mpi PROPERTIES RUN_SERIAL TRUE)
  apx_test_tier(mpi slow 300)
endif()
# `cmake --install` into a fresh prefix: the layout, a find_package(apx) project built and run
# against it, the man pages and the bash completion (tests/install_test.sh)
if(APX_SANITIZE STREQUAL "")
  add_test(NAME install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  apx_test_tier(install fast 300)
endif()

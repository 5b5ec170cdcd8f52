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
foreach(tag closed-form bruteforce modes arithmetic finite-difference inputs estimate claims gridworld training optimum bounds numbers score import export reliability)
  add_test(NAME unit-${tag} COMMAND apx_tests "[${tag}]")
  apx_test_tier(unit-${tag} "fast;sanitize" 300)
endforeach()
# The command line by topic (tests/cli/TOPIC.sh, sharing tests/cli/common.sh): topic, tier, timeout.
foreach(entry errors:fast,sanitize:120 verify:fast,sanitize:120 sample:fast,sanitize:60 auto:slow:600 optimize:fast:300
              bench:fast:120 readme:fast,sanitize:60 interrupt:fast,sanitize:60 gridworld:fast,sanitize:120
              bounds:fast,sanitize:120 trajectory:fast:300 misc:fast,sanitize:120 import:fast,sanitize:120)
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
  add_test(NAME python COMMAND ${Python3_EXECUTABLE} -m pytest -q ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python PROPERTIES ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python")
  apx_test_tier(python fast 600)
  add_test(NAME readme-fast COMMAND bash ${PROJECT_SOURCE_DIR}/tools/readme-check.sh --fast)
  apx_test_tier(readme-fast fast 600)
  add_test(NAME readme-all COMMAND bash ${PROJECT_SOURCE_DIR}/tools/readme-check.sh --all)
  apx_test_tier(readme-all long 3600)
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

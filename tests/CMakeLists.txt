# Every tests/test_*.cpp is part of one Catch2 binary; ctest runs it by tag so failures are named.
file(GLOB APX_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The tests of the arithmetic itself (tests/certified/) include CGAL: they alone get its
# rounding flag, like the certified code they test.
file(GLOB APX_CERTIFIED_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/certified/test_*.cpp)
add_library(apx_tests_certified OBJECT ${APX_CERTIFIED_TESTS})
target_link_libraries(apx_tests_certified PRIVATE apxcore Catch2::Catch2 CGAL::CGAL)
target_compile_definitions(apx_tests_certified PRIVATE APX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(apx_tests ${APX_TEST_SOURCES} $<TARGET_OBJECTS:apx_tests_certified>)
target_link_libraries(apx_tests PRIVATE apxcore apxproofs apxproofs_lp Catch2::Catch2 Eigen3::Eigen)
target_compile_definitions(apx_tests PRIVATE APX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

foreach(tag closed-form bruteforce modes arithmetic finite-difference inputs estimate claims gridworld training optimum bounds numbers score import export reliability)
  add_test(NAME unit-${tag} COMMAND apx_tests "[${tag}]")
endforeach()
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:apx> ${PROJECT_SOURCE_DIR})
# CGAL's rounding flag only on the certified code (the compile database, CMAKE_EXPORT_COMPILE_COMMANDS)
add_test(NAME build-flags COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/check_build_flags.py ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME cli-writes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/write_test.sh $<TARGET_FILE:apx> ${PROJECT_SOURCE_DIR})
add_test(NAME cli-threads COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_threads_test.sh $<TARGET_FILE:apx> ${PROJECT_SOURCE_DIR})
# ThreadSanitizer's build (tools/sanitize.sh thread) runs the threaded unit tests as one test
if(APX_SANITIZE STREQUAL "thread")
  add_test(NAME unit-threads COMMAND apx_tests "[threads]")
endif()
# the memory guards under ulimit -v (not under a sanitizer: its shadow memory exceeds any limit)
if(APX_SANITIZE STREQUAL "")
  add_test(NAME cli-memory COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/memory_test.sh $<TARGET_FILE:apx> ${PROJECT_SOURCE_DIR})
endif()
add_test(NAME cli-resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/resume_test.sh $<TARGET_FILE:apx> ${PROJECT_SOURCE_DIR})

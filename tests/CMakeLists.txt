# Every tests/test_*.cpp is part of one Catch2 binary; ctest runs it by tag so failures are named.
file(GLOB APX_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(apx_tests ${APX_TEST_SOURCES})
target_link_libraries(apx_tests PRIVATE apxcore apxproofs apxproofs_lp Catch2::Catch2 Eigen3::Eigen)
target_compile_definitions(apx_tests PRIVATE APX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

foreach(tag closed-form bruteforce modes arithmetic finite-difference inputs estimate claims gridworld training optimum bounds)
  add_test(NAME unit-${tag} COMMAND apx_tests "[${tag}]")
endforeach()
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:apx> ${PROJECT_SOURCE_DIR})

add_executable(apx_tests test_main.cpp)
target_link_libraries(apx_tests PRIVATE apxcore Catch2::Catch2)

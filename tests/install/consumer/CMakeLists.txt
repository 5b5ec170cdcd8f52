# A project of apx's users: apx found as an installed package (tests/install_test.sh).
cmake_minimum_required(VERSION 3.22)
project(apx_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(apx CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer apx::apx)

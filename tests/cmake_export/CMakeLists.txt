# A tiny consumer of the installed lhmp package (find_package(lhmp)), built by the tests.
cmake_minimum_required(VERSION 3.20)
project(lhmp_consumer LANGUAGES CXX)
find_package(lhmp REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lhmp::io lhmp::eval)

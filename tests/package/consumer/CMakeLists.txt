# A project outside roughgas that uses the installed package, as a user's would.
cmake_minimum_required(VERSION 3.22)
project(roughgas_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(roughgas 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE roughgas::roughgas)

# A user's project: finds the installed pantilt and links the umbrella target.
cmake_minimum_required(VERSION 3.21)
project(pantilt_consumer LANGUAGES CXX)
find_package(pantilt 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE pantilt::pantilt)

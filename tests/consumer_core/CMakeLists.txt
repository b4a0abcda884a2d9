# A user's project that only aims a calibrated rig: pantilt's core component, which needs Eigen
# alone (the install test hides Ceres, OpenCV, yaml-cpp and pkg-config from CMake).
cmake_minimum_required(VERSION 3.21)
project(pantilt_core_consumer LANGUAGES CXX)
find_package(pantilt 0.1 CONFIG REQUIRED COMPONENTS core)
if(TARGET pantilt::io OR TARGET pantilt::pantilt)
  message(FATAL_ERROR "COMPONENTS core loaded more than pantilt::core")
endif()
add_executable(consumer_core main.cpp)
target_link_libraries(consumer_core PRIVATE pantilt::core)

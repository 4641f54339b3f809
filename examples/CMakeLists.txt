# Stand-alone build of the examples against an installed cpmsim:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<install prefix>
cmake_minimum_required(VERSION 3.16)
project(cpmsim_examples LANGUAGES CXX)
find_package(cpmsim 0.1 REQUIRED)
add_executable(example_01_circle_tracking 01_circle_tracking.cpp)
target_link_libraries(example_01_circle_tracking PRIVATE cpmsim::cpmsim)
add_executable(example_02_custom_control_law 02_custom_control_law.cpp)
target_link_libraries(example_02_custom_control_law PRIVATE cpmsim::cpmsim)

cmake_minimum_required(VERSION 3.16)
project(cpmsim VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Model, control and simulation of the 3-PRRR Cartesian Parallel Manipulator")

option(CPMSIM_BUILD_TESTS "Build the tests" ON)
option(CPMSIM_BUILD_EXAMPLES "Build the examples" ON)
option(CPMSIM_BUILD_CLI "Build the cpmsim command-line tool" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(tomlplusplus REQUIRED)

add_library(cpmsim
  src/controller.cpp
  src/dynamics.cpp
  src/io.cpp
  src/kinematics.cpp
  src/model.cpp
  src/paper.cpp
  src/scenario.cpp
  src/simulation.cpp
  src/trajectory.cpp)
add_library(cpmsim::cpmsim ALIAS cpmsim)
target_compile_features(cpmsim PUBLIC cxx_std_17)
target_include_directories(cpmsim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cpmsim
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt tomlplusplus::tomlplusplus)
target_compile_options(cpmsim PRIVATE -Wall -Wextra -Wpedantic)
set_target_properties(cpmsim PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(CPMSIM_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  add_executable(cpmsim_cli app/main.cpp app/commands.cpp)
  target_link_libraries(cpmsim_cli PRIVATE cpmsim::cpmsim CLI11::CLI11 fmt::fmt)
  target_compile_options(cpmsim_cli PRIVATE -Wall -Wextra -Wpedantic)
  # The tool is build/cpmsim, beside this file's build folder.
  set_target_properties(cpmsim_cli PROPERTIES OUTPUT_NAME cpmsim
                        RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  install(TARGETS cpmsim_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(CPMSIM_BUILD_EXAMPLES)
  add_executable(example_01_circle_tracking examples/01_circle_tracking.cpp)
  target_link_libraries(example_01_circle_tracking PRIVATE cpmsim::cpmsim)
endif()

# Installation as a CMake package: find_package(cpmsim) gives cpmsim::cpmsim.
include(CMakePackageConfigHelpers)
install(TARGETS cpmsim EXPORT cpmsimTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/cpmsim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT cpmsimTargets NAMESPACE cpmsim:: FILE cpmsimTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cpmsim)
configure_package_config_file(cmake/cpmsimConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/cpmsimConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cpmsim)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cpmsimConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cpmsimConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/cpmsimConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cpmsim)

if(CPMSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()

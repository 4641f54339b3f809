find_package(GTest REQUIRED)
include(GoogleTest)

set(CPMSIM_TESTS
  kinematics_test
  dynamics_test
  trajectory_test
  controller_test
  simulation_test
  scenario_test
  paper_test)
foreach(name ${CPMSIM_TESTS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE cpmsim::cpmsim GTest::gtest GTest::gtest_main)
    target_compile_options(${name} PRIVATE -Wall -Wextra)
    target_compile_definitions(${name} PRIVATE
      CPMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

add_test(NAME package_consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer_test.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh AND TARGET cpmsim_cli)
  add_test(NAME cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli PROPERTIES TIMEOUT 300)
endif()

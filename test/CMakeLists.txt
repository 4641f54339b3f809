find_package(GTest REQUIRED)
include(GoogleTest)

# One folder a module, as in include/cpmsim/ and src/. A listed file that is missing fails the
# configure (add_executable), so a test cannot silently drop out.
set(CPMSIM_TESTS
  kinematics/kinematics_test
  dynamics/dynamics_test
  trajectory/trajectory_test
  control/controller_test
  control/anfis_test
  control/adaptive_test
  control/sliding_mode_test
  sim/law_state_test
  sim/simulation_test
  sim/closed_loop_test
  sim/allocation_test
  sim/robustness_test
  sim/real_plant_test
  io/scenario_test
  io/output_test
  io/report_test
  io/overrides_test
  study/paper_test
  study/batch_test
  study/tuning_test
  study/feasibility_test
  study/warnings_test
  study/uncertainty_test
  study/study_test
  study/compare_test
  plant/mjcf_test
  plant/friction_test
  identification/regressor_test
  identification/identify_test
  identification/excitation_test)
if(CPMSIM_WITH_MUJOCO)
  list(APPEND CPMSIM_TESTS validation/mujoco_test plant/mujoco_friction_test)
endif()
foreach(path ${CPMSIM_TESTS})
  get_filename_component(name ${path} NAME)
  add_executable(${name} ${path}.cpp)
  target_link_libraries(${name} PRIVATE cpmsim::cpmsim GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_compile_definitions(${name} PRIVATE
    CPMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()
if(CPMSIM_WITH_MUJOCO)
  # mujoco_test also calls MuJoCo itself (loads the exported file, reads its kinematics).
  target_link_libraries(mujoco_test PRIVATE mujoco::mujoco)
  target_link_libraries(mujoco_friction_test PRIVATE mujoco::mujoco)
  if(TARGET cpmsim_cli)
    add_test(NAME mujoco_cli
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/mujoco_cli_test.sh
                     $<TARGET_FILE:cpmsim_cli> ${PROJECT_SOURCE_DIR})
    set_tests_properties(mujoco_cli PROPERTIES TIMEOUT 300)
  endif()
endif()

add_test(NAME package_consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/package_consumer_test.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
if(TARGET cpmsim_cli)
  add_test(NAME cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli PROPERTIES TIMEOUT 300)
  add_test(NAME identify_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/identify_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(identify_cli PROPERTIES TIMEOUT 300)
  add_test(NAME excite_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/excite_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(excite_cli PROPERTIES TIMEOUT 300)
  add_test(NAME compare_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/compare_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(compare_cli PROPERTIES TIMEOUT 300)
  add_test(NAME closed_loop_table
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/readme_table_test.sh
                   $<TARGET_FILE:cpmsim_cli> ${PROJECT_SOURCE_DIR} closed-loop-table.sh 26)
  set_tests_properties(closed_loop_table PROPERTIES TIMEOUT 300)
  add_test(NAME anfis_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/anfis_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(anfis_cli PROPERTIES TIMEOUT 600)
  add_test(NAME study_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/study_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(study_cli PROPERTIES TIMEOUT 300)
  # Warnings, feasibility's exit 4, table3's sentences, postures' cond(M) and tie-break.
  add_test(NAME answers_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/answers_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(answers_cli PROPERTIES TIMEOUT 300)
  # --set, sweep, merge, shards, resume after Ctrl-C, montecarlo and (when mpirun is there) 2 ranks.
  add_test(NAME sweep_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(sweep_cli PROPERTIES TIMEOUT 1500)
  # The overall progress bar on a terminal (a pty from util-linux script), none otherwise.
  add_test(NAME progress_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/progress_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(progress_cli PROPERTIES TIMEOUT 300)
endif()
# The README's real-robot table (scripts/real-robot-table.sh) is this build's output (Release
# only, as golden_outputs: other flags may change the last digits).
if(TARGET cpmsim_cli AND NOT CPMSIM_SANITIZE AND CMAKE_BUILD_TYPE STREQUAL "Release")
  add_test(NAME real_robot_table
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/readme_table_test.sh
                   $<TARGET_FILE:cpmsim_cli> ${PROJECT_SOURCE_DIR} real-robot-table.sh 18)
  set_tests_properties(real_robot_table PROPERTIES TIMEOUT 300)
  # The README's controller comparison (scripts/compare-table.sh): 3 x 11 laws, 200 robots in
  # case (c), about a minute on two cores.
  add_test(NAME compare_table
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/readme_table_test.sh
                   $<TARGET_FILE:cpmsim_cli> ${PROJECT_SOURCE_DIR} compare-table.sh 42)
  set_tests_properties(compare_table PROPERTIES TIMEOUT 900)
endif()
# Edge inputs of the command line (odd files and output paths, a full disk, huge numbers) and
# bit-identical outputs across processes.
if(TARGET cpmsim_cli)
  add_test(NAME robustness_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/robustness_cli_test.sh
                   $<TARGET_FILE:cpmsim_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(robustness_cli PROPERTIES TIMEOUT 600)
endif()

# The HTML report (--report) opened in headless chromium: needs node, Debian's chromium and
# `npm ci` in web/ (scripts/test.sh sets all three up).
if(TARGET cpmsim_cli)
  find_program(CPMSIM_NODE node)
  find_program(CPMSIM_CHROMIUM NAMES chromium chromium-browser)
  if(NOT CPMSIM_NODE OR NOT CPMSIM_CHROMIUM)
    message(WARNING "node or chromium not found: the report test will fail "
                    "(CPMSIM_WITH_BROWSER=1 bash scripts/install-deps.sh installs them)")
  endif()
  add_test(NAME report_browser
           COMMAND ${CPMSIM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/report_browser_test.mjs
                   --cpmsim $<TARGET_FILE:cpmsim_cli> --root ${PROJECT_SOURCE_DIR}
                   --web ${PROJECT_SOURCE_DIR}/web --chromium ${CPMSIM_CHROMIUM})
  set_tests_properties(report_browser PROPERTIES TIMEOUT 600)
endif()

# The examples run and check their own claims (exit code).
if(TARGET example_02_custom_control_law)
  add_test(NAME example_custom_control_law COMMAND example_02_custom_control_law)
endif()

# Every JSON and CSV output of the CLI on the committed scenarios, byte for byte against the
# reference in golden/expected (taken from the main before the Plant/Controller split). Only in
# an uninstrumented Release build: other flags may change the last bits of the results.
if(TARGET cpmsim_cli AND NOT CPMSIM_SANITIZE AND CMAKE_BUILD_TYPE STREQUAL "Release")
  add_test(NAME golden_outputs
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden/compare.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(golden_outputs PROPERTIES TIMEOUT 600)
endif()

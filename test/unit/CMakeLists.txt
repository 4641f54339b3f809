# Every case of these programs has the labels unit and sanitize (test/CMakeLists.txt): a folder's
# labels are the only way to give discovered tests two.
set_property(DIRECTORY PROPERTY LABELS unit sanitize)

# One program a module, in test/<module>/ as in include/cpmsim/ and src/. A listed file that is
# missing fails the configure (add_executable), so a test cannot silently drop out.
set(CPMSIM_TESTS
  kinematics/kinematics_test
  dynamics/dynamics_test
  dynamics/joint_forces_test
  trajectory/trajectory_test
  control/controller_test
  control/anfis_test
  control/adaptive_test
  control/sliding_mode_test
  sim/law_state_test
  analysis/stability_test
  sim/simulation_test
  sim/sizing_test
  sim/moves_test
  sim/closed_loop_test
  sim/allocation_test
  sim/lanes_test
  sim/robustness_test
  sim/real_plant_test
  io/scenario_test
  io/scenario_keys_test
  io/output_test
  output/report_test
  io/overrides_test
  study/paper_test
  study/batch_test
  study/tuning_test
  study/feasibility_test
  study/workspace_test
  study/design_journal_test
  study/design_test
  study/retime_test
  study/size_test
  study/health_test
  study/warnings_test
  io/uncertainty_test
  study/study_test
  study/compare_test
  study/run_journal_test
  plant/mjcf_test
  dynamics/friction_test
  dynamics/friction_math_test
  identification/regressor_test
  identification/identify_test
  study/excitation_test)
if(CPMSIM_WITH_MUJOCO)
  list(APPEND CPMSIM_TESTS validation/mujoco_test plant/mujoco_friction_test
       validation/mujoco_joint_forces_test)
endif()
# The two programs that cost the sanitized CI most (tuning_test: 55 s to compile and 110 s of
# runs under ASan; excitation_test: 85 s to compile), whose code the CLI tests run under the
# sanitizers as well (tune in study_cli, excite in excite_cli): in a sanitized tree only with
# CPMSIM_SANITIZE_HEAVY_TESTS=ON, which scripts/sanitize.sh --all (scripts/ci-full.sh) sets.
option(CPMSIM_SANITIZE_HEAVY_TESTS "Also build tuning_test and excitation_test in a sanitized tree" OFF)
set(CPMSIM_HEAVY_TESTS study/tuning_test study/excitation_test)
if((CPMSIM_SANITIZE OR CPMSIM_BUILD_FUZZERS) AND NOT CPMSIM_SANITIZE_HEAVY_TESTS)
  list(REMOVE_ITEM CPMSIM_TESTS ${CPMSIM_HEAVY_TESTS})
endif()
# The light programs are one, unit_tests, compiled as a unity build in batches of
# CPMSIM_UNIT_BATCH files (each batch one translation unit: GoogleTest's, Eigen's and the
# library's headers parsed and their templates instantiated once a batch instead of once a file);
# the heavy ones stay programs of their own, which a sanitized tree can leave out.
set(CPMSIM_UNIT_BATCH 8 CACHE STRING "Test files per translation unit of unit_tests (unity build)")
set(unit_sources)
foreach(path ${CPMSIM_TESTS})
  if(NOT path IN_LIST CPMSIM_HEAVY_TESTS)
    list(APPEND unit_sources ${CMAKE_CURRENT_SOURCE_DIR}/../${path}.cpp)
  endif()
endforeach()
function(cpmsim_unit_program name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE cpmsim::cpmsim GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_compile_definitions(${name} PRIVATE CPMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # friction_math_test calls SLEEF itself (its portable and SSE2 forms, against the library's).
  target_link_libraries(${name} PRIVATE ${CPMSIM_SLEEF_LIBRARY})
  if(CPMSIM_WITH_MUJOCO)
    # mujoco_test also calls MuJoCo itself (loads the exported file, reads its kinematics).
    target_link_libraries(${name} PRIVATE mujoco::mujoco)
  endif()
endfunction()
cpmsim_unit_program(unit_tests ${unit_sources})
set_target_properties(unit_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${CPMSIM_UNIT_BATCH})
gtest_discover_tests(unit_tests DISCOVERY_TIMEOUT 120)
foreach(path ${CPMSIM_TESTS})
  if(path IN_LIST CPMSIM_HEAVY_TESTS)
    get_filename_component(name ${path} NAME)
    cpmsim_unit_program(${name} ${CMAKE_CURRENT_SOURCE_DIR}/../${path}.cpp)
    # Also labelled sanitize_heavy: the sanitized CI leaves them out (above).
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS sanitize_heavy)
  endif()
endforeach()

find_package(GTest REQUIRED)
include(GoogleTest)

# Every test has one label of its kind; the kinds that exercise the project's C++ code also get
# the label `sanitize`, and scripts/sanitize.sh runs those (ctest -L sanitize) under ASan, LSan and
# UBSan. The rest re-check an artefact that is not C++ (a page, a package, a documented table, a
# Python binding that cannot load an instrumented library) and run once, in the Release build
# (scripts/test.sh, which runs every label). This list is the one place that decides.
#   unit     GoogleTest cases                          sanitize
#   cli      the command-line tool end to end          sanitize
#   example  the C++ examples checking their claims    sanitize
#   docs     the tables and figures of the README and docs/, the generated references, the
#            benchmark-table tool
#   browser  the HTML report in headless chromium
#   package  the installed CMake package, consumed
#   golden   the CLI's outputs byte for byte (Release only: other flags change the last bits)
#   python   pytest and the Python examples
#   layers   the includes against the layers of docs/architecture.md (a source check)
set(CPMSIM_SANITIZED_KINDS unit cli example)
# COST (where set): the test's seconds in a Release run on 2 cores, so that ctest starts the
# longest first also in a cold build, which has no Testing/Temporary/CTestCostData.txt yet.
function(cpmsim_test_kind kind)
  set(labels ${kind})
  if(kind IN_LIST CPMSIM_SANITIZED_KINDS)
    list(APPEND labels sanitize)
  endif()
  set_tests_properties(${ARGN} PROPERTIES LABELS "${labels}")
  # In an instrumented build a run is 10-15 times slower: the CLI tests cut what only repeats
  # code already run there (test/cli/lib.sh, INSTRUMENTED), and size their interrupted studies.
  if(kind STREQUAL "cli" AND (CPMSIM_SANITIZE OR CPMSIM_BUILD_FUZZERS))
    set_property(TEST ${ARGN} APPEND PROPERTY ENVIRONMENT CPMSIM_TEST_INSTRUMENTED=1)
  endif()
endfunction()

# The layers of the tree: no #include climbs the order of docs/architecture.md (sources only).
find_program(CPMSIM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(CPMSIM_PYTHON3 python3)
add_test(NAME layers COMMAND ${CPMSIM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/layers/layers_test.py
                             ${PROJECT_SOURCE_DIR})
cpmsim_test_kind(layers layers)

# The GoogleTest programs (test/unit/CMakeLists.txt: their folder gives every discovered case the
# labels unit and sanitize, which gtest_discover_tests cannot give two of).
add_subdirectory(unit)

if(CPMSIM_WITH_MUJOCO)
  if(TARGET cpmsim_cli)
    add_test(NAME mujoco_cli
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/mujoco_cli_test.sh
                     $<TARGET_FILE:cpmsim_cli> ${PROJECT_SOURCE_DIR})
    cpmsim_test_kind(cli mujoco_cli)
    set_tests_properties(mujoco_cli PROPERTIES TIMEOUT 300 COST 46)
  endif()
endif()

# The installed package, consumed as a user would; not in an instrumented build, whose package
# is no product (its core links the shared fmt instead of compiling it in: top CMakeLists.txt).
if(NOT CPMSIM_SANITIZE AND NOT CPMSIM_BUILD_FUZZERS)
  add_test(NAME package_consumer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/package_consumer_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(package package_consumer)
  # Exit 77: every check ran but the one that needs a private mount namespace (see the script).
  set_tests_properties(package_consumer PROPERTIES SKIP_RETURN_CODE 77)
endif()
if(TARGET cpmsim_cli)
  add_test(NAME cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli cli)
  set_tests_properties(cli PROPERTIES TIMEOUT 300)
  add_test(NAME identify_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/identify_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli identify_cli)
  set_tests_properties(identify_cli PROPERTIES TIMEOUT 300)
  add_test(NAME excite_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/excite_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli excite_cli)
  set_tests_properties(excite_cli PROPERTIES TIMEOUT 300)
  add_test(NAME joint_forces_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/joint_forces_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli joint_forces_cli)
  set_tests_properties(joint_forces_cli PROPERTIES TIMEOUT 300)
  add_test(NAME compare_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/compare_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli compare_cli)
  set_tests_properties(compare_cli PROPERTIES TIMEOUT 300 COST 5)
  add_test(NAME closed_loop_table
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/readme_table_test.sh
                   $<TARGET_FILE:cpmsim_cli> ${PROJECT_SOURCE_DIR} closed-loop-table.sh 26
                   docs/real-robot.md)
  cpmsim_test_kind(docs closed_loop_table)
  set_tests_properties(closed_loop_table PROPERTIES TIMEOUT 300)
  add_test(NAME stability_table
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/readme_table_test.sh
                   $<TARGET_FILE:cpmsim_cli> ${PROJECT_SOURCE_DIR} stability-table.sh 21
                   docs/design-questions.md)
  cpmsim_test_kind(docs stability_table)
  set_tests_properties(stability_table PROPERTIES TIMEOUT 300)
  # The retime table of docs/design-questions.md (scripts/retime-table.sh): header, rule and 6 scenarios.
  add_test(NAME retime_table
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/readme_table_test.sh
                   $<TARGET_FILE:cpmsim_cli> ${PROJECT_SOURCE_DIR} retime-table.sh 8
                   docs/design-questions.md)
  cpmsim_test_kind(docs retime_table)
  set_tests_properties(retime_table PROPERTIES TIMEOUT 300)
  add_test(NAME anfis_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/anfis_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli anfis_cli)
  set_tests_properties(anfis_cli PROPERTIES TIMEOUT 600)
  # The design limits and the usable workspace (cpmsim workspace, strokes, excite within them).
  add_test(NAME design_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/design_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli design_cli)
  set_tests_properties(design_cli PROPERTIES TIMEOUT 300 COST 3)
  add_test(NAME study_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/study_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli study_cli)
  set_tests_properties(study_cli PROPERTIES TIMEOUT 300 COST 4)
  # workspace --report: the assets checked first, all outputs or none, the data the CSV's rows.
  add_test(NAME workspace_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/workspace_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli workspace_cli)
  set_tests_properties(workspace_cli PROPERTIES TIMEOUT 300)
  # Warnings, feasibility's exit 4, table3's sentences, postures' cond(M) and tie-break.
  add_test(NAME answers_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/answers_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli answers_cli)
  set_tests_properties(answers_cli PROPERTIES TIMEOUT 300)
  # --set, sweep, merge, shards, resume after Ctrl-C, montecarlo.
  add_test(NAME sweep_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli sweep_cli)
  set_tests_properties(sweep_cli PROPERTIES TIMEOUT 1500 COST 24)
  # montecarlo and sweep in SIMD lanes: the bytes of --lanes 1.
  add_test(NAME lanes_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/lanes_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli lanes_cli)
  set_tests_properties(lanes_cli PROPERTIES TIMEOUT 600 COST 30)
  # sweep and montecarlo on 2 MPI ranks: in every build with MPI (whose configure found mpirun).
  if(CPMSIM_WITH_MPI)
    add_test(NAME mpi_cli
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/mpi_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                     ${PROJECT_SOURCE_DIR} ${MPIEXEC_EXECUTABLE})
    cpmsim_test_kind(cli mpi_cli)
    set_tests_properties(mpi_cli PROPERTIES TIMEOUT 300)
  endif()
  # The overall progress bar on a terminal (a pty from util-linux script), none otherwise.
  # Ctrl-C in every study command: exit 130 and what finished written, or nothing.
  add_test(NAME interrupt_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/interrupt_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli interrupt_cli)
  set_tests_properties(interrupt_cli PROPERTIES TIMEOUT 300)
  # Crash-safe sweep and montecarlo: SIGKILL at several moments then --resume gives the
  # uninterrupted run's bytes; SIGTERM exits 143; journals of other studies refused.
  add_test(NAME journal_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/journal_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli journal_cli)
  set_tests_properties(journal_cli PROPERTIES TIMEOUT 300 COST 8)
  # Crash-safe design search: SIGKILL at several moments then --resume gives the uninterrupted
  # search's bytes; SIGTERM and Ctrl-C exit 143 and 130 writing nothing; other searches' journals
  # refused.
  add_test(NAME design_journal_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/design_journal_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli design_journal_cli)
  set_tests_properties(design_journal_cli PROPERTIES TIMEOUT 300 COST 10)
  # Crash-safe tune and postures, and compare: SIGKILL at several moments then --resume gives the
  # uninterrupted run's bytes; SIGTERM exits 143 writing a part marked so; other runs' journals
  # refused.
  add_test(NAME tune_journal_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/tune_journal_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli tune_journal_cli)
  set_tests_properties(tune_journal_cli PROPERTIES TIMEOUT 300 COST 12)
  add_test(NAME compare_journal_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/compare_journal_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli compare_journal_cli)
  set_tests_properties(compare_journal_cli PROPERTIES TIMEOUT 300 COST 8)
  add_test(NAME progress_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/progress_cli_test.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli progress_cli)
  set_tests_properties(progress_cli PROPERTIES TIMEOUT 300)
endif()
# The real-robot table of docs/real-robot.md (scripts/real-robot-table.sh) is this build's output (Release
# only, as golden_outputs: other flags may change the last digits).
if(TARGET cpmsim_cli AND NOT CPMSIM_SANITIZE AND CMAKE_BUILD_TYPE STREQUAL "Release")
  add_test(NAME real_robot_table
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/readme_table_test.sh
                   $<TARGET_FILE:cpmsim_cli> ${PROJECT_SOURCE_DIR} real-robot-table.sh 18
                   docs/real-robot.md)
  cpmsim_test_kind(docs real_robot_table)
  set_tests_properties(real_robot_table PROPERTIES TIMEOUT 300)
  # The controller comparison of docs/controllers.md (scripts/compare-table.sh): 3 x 11 laws, 200 robots in
  # case (c), about a minute on two cores.
  add_test(NAME compare_table
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/readme_table_test.sh
                   $<TARGET_FILE:cpmsim_cli> ${PROJECT_SOURCE_DIR} compare-table.sh 42
                   docs/controllers.md)
  cpmsim_test_kind(docs compare_table)
  set_tests_properties(compare_table PROPERTIES TIMEOUT 900 COST 60)
  # The README's Table 3 (scripts/table3-table.sh): header, rule and the four controllers.
  add_test(NAME table3_table
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/readme_table_test.sh
                   $<TARGET_FILE:cpmsim_cli> ${PROJECT_SOURCE_DIR} table3-table.sh 6 README.md)
  cpmsim_test_kind(docs table3_table)
  # The marked shell blocks of the README and the tutorial run, and print what they quote
  # (test/docs/doc_commands_test.py); the Python one needs the bindings.
  if(CPMSIM_WITH_PYTHON)
    add_test(NAME docs_commands
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/doc_commands_test.py
                     --build ${PROJECT_BINARY_DIR} README.md docs/getting-started.md docs/workspace.md docs/design.md)
    cpmsim_test_kind(docs docs_commands)
    set_tests_properties(docs_commands PROPERTIES TIMEOUT 300 COST 10)
  endif()
endif()
# Edge inputs of the command line (odd files and output paths, a full disk, huge numbers) and
# bit-identical outputs across processes.
if(TARGET cpmsim_cli)
  add_test(NAME robustness_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/robustness_cli_test.sh
                   $<TARGET_FILE:cpmsim_cli> ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(cli robustness_cli)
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
  cpmsim_test_kind(browser report_browser)
  set_tests_properties(report_browser PROPERTIES TIMEOUT 600 COST 66)
  # The workspace report (workspace --report) against the CSV of the same run.
  add_test(NAME workspace_report_browser
           COMMAND ${CPMSIM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/workspace_report_browser_test.mjs
                   --cpmsim $<TARGET_FILE:cpmsim_cli> --root ${PROJECT_SOURCE_DIR}
                   --web ${PROJECT_SOURCE_DIR}/web --chromium ${CPMSIM_CHROMIUM})
  cpmsim_test_kind(browser workspace_report_browser)
  set_tests_properties(workspace_report_browser PROPERTIES TIMEOUT 300 COST 10)
  # The design report (design --report) against the JSON of the same search.
  add_test(NAME design_report_browser
           COMMAND ${CPMSIM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/design_report_browser_test.mjs
                   --cpmsim $<TARGET_FILE:cpmsim_cli> --root ${PROJECT_SOURCE_DIR}
                   --web ${PROJECT_SOURCE_DIR}/web --chromium ${CPMSIM_CHROMIUM})
  cpmsim_test_kind(browser design_report_browser)
  set_tests_properties(design_report_browser PROPERTIES TIMEOUT 300 COST 8)
endif()

# The examples run and check their own claims (exit code).
if(TARGET example_02_custom_control_law)
  add_test(NAME example_custom_control_law COMMAND example_02_custom_control_law)
  cpmsim_test_kind(example example_custom_control_law)
endif()

# Every JSON and CSV output of the CLI on the committed scenarios, byte for byte against the
# reference in golden/expected (taken from the main before the Plant/Controller split). Only in
# an uninstrumented Release build: other flags may change the last bits of the results.
if(TARGET cpmsim_cli AND NOT CPMSIM_SANITIZE AND CMAKE_BUILD_TYPE STREQUAL "Release")
  add_test(NAME golden_outputs
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden/compare.sh $<TARGET_FILE:cpmsim_cli>
                   ${PROJECT_SOURCE_DIR})
  cpmsim_test_kind(golden golden_outputs)
  set_tests_properties(golden_outputs PROPERTIES TIMEOUT 600 COST 65)
endif()

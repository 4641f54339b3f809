# HTML reports (include/cpmsim/output/report.hpp). The page's own script and style (web/report/) are
# compiled into the library; the npm libraries it inlines (three.js, uPlot) are read when a
# report is written, from CPMSIM_REPORT_ASSETS_DIR (default: web/node_modules, made by `npm ci`
# in web/), which --report-assets, the environment variable CPMSIM_REPORT_ASSETS and an
# installed copy beside the executable (below) override.
set(CPMSIM_REPORT_ASSETS_DIR "${PROJECT_SOURCE_DIR}/web/node_modules" CACHE PATH
    "Default folder of the npm libraries inlined into HTML reports")

set(_report_page_sources
  ${PROJECT_SOURCE_DIR}/web/report/report.js
  ${PROJECT_SOURCE_DIR}/web/report/report.css)
set(_report_page_cpp ${PROJECT_BINARY_DIR}/generated/report_page.cpp)
add_custom_command(
  OUTPUT ${_report_page_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${_report_page_cpp} -DNAMESPACE=cpmsim::detail
          -DNAMES=report_page_script|report_page_style
          "-DFILES=${PROJECT_SOURCE_DIR}/web/report/report.js|${PROJECT_SOURCE_DIR}/web/report/report.css"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${_report_page_sources} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding the report page (web/report/)"
  VERBATIM)
target_sources(cpmsim PRIVATE ${_report_page_cpp})
target_compile_definitions(cpmsim PRIVATE
  CPMSIM_REPORT_ASSETS_DIR="${CPMSIM_REPORT_ASSETS_DIR}")

# Installed, the report's npm libraries go to <prefix>/share/cpmsim/report-assets (the files of
# report_asset_files() in src/output/report.cpp, the two package.json files that give their
# versions, and their licences), where report_assets_dir() finds them relative to the running
# executable (/proc/self/exe: <prefix>/bin/../share/cpmsim/report-assets), after --report-assets
# and $CPMSIM_REPORT_ASSETS and before the build's default above.
option(CPMSIM_INSTALL_REPORT_ASSETS
       "Install the report's npm libraries from CPMSIM_REPORT_ASSETS_DIR (needs `npm ci` in web/)" ON)
set(CPMSIM_INSTALL_REPORT_ASSETS_DIR ${CMAKE_INSTALL_DATADIR}/cpmsim/report-assets)
if(IS_ABSOLUTE "${CMAKE_INSTALL_DATADIR}")
  set(_report_assets_from_exe "${CPMSIM_INSTALL_REPORT_ASSETS_DIR}")
elseif(IS_ABSOLUTE "${CMAKE_INSTALL_BINDIR}")
  set(_report_assets_from_exe "${CMAKE_INSTALL_FULL_DATADIR}/cpmsim/report-assets")
else()
  # Relative to the executable's folder, so that the installed tree can be moved as a whole.
  file(RELATIVE_PATH _report_assets_from_exe "/prefix/${CMAKE_INSTALL_BINDIR}"
       "/prefix/${CPMSIM_INSTALL_REPORT_ASSETS_DIR}")
endif()
if(NOT CPMSIM_INSTALL_REPORT_ASSETS)
  set(_report_assets_from_exe "")
endif()
target_compile_definitions(cpmsim PRIVATE
  CPMSIM_INSTALLED_REPORT_ASSETS="${_report_assets_from_exe}")

if(CPMSIM_INSTALL_REPORT_ASSETS)
  set(_report_asset_files
    three/build/three.min.js
    three/examples/js/controls/OrbitControls.js
    three/package.json
    three/LICENSE
    uplot/dist/uPlot.iife.min.js
    uplot/dist/uPlot.min.css
    uplot/package.json
    uplot/LICENSE)
  set(_report_asset_paths "")
  foreach(_file IN LISTS _report_asset_files)
    list(APPEND _report_asset_paths "${CPMSIM_REPORT_ASSETS_DIR}/${_file}")
  endforeach()
  # Checked when installing, so that a build without `npm ci` configures and builds.
  install(CODE "
    foreach(_file IN ITEMS ${_report_asset_paths})
      if(NOT EXISTS \"\${_file}\")
        message(FATAL_ERROR \"cpmsim: report asset \${_file} not found: run `npm ci` in web/ \"
                            \"(scripts/web-deps.sh), or configure with \"
                            \"-DCPMSIM_INSTALL_REPORT_ASSETS=OFF\")
      endif()
    endforeach()")
  foreach(_file IN LISTS _report_asset_files)
    get_filename_component(_dir "${_file}" DIRECTORY)
    install(FILES "${CPMSIM_REPORT_ASSETS_DIR}/${_file}"
            DESTINATION "${CPMSIM_INSTALL_REPORT_ASSETS_DIR}/${_dir}")
  endforeach()
endif()

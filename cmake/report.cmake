# HTML reports (include/cpmsim/io/report.hpp). The page's own script and style (web/report/) are
# compiled into the library; the npm libraries it inlines (three.js, uPlot) are read when a
# report is written, from CPMSIM_REPORT_ASSETS_DIR (default: web/node_modules, made by `npm ci`
# in web/), which the environment variable CPMSIM_REPORT_ASSETS or --report-assets override.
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

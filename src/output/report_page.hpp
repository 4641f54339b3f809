#pragma once
// The report page's own script and style (web/report/report.js and report.css), compiled into
// the library by cmake/embed_text.cmake. Internal: not installed.

namespace cpmsim::detail {

const char* report_page_script();
const char* report_page_style();

}  // namespace cpmsim::detail

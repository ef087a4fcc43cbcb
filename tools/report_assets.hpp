#pragma once
// The report page's static files (tools/report_assets/: index.html, report.css, report.js),
// compiled into the program by tools/report_assets/embed.cmake so that `laxray report` needs
// no source tree.
#include <vector>

namespace laxray {

struct ReportAsset {
  const char* name;     // file name inside the report folder
  const char* content;  // its text
};

const std::vector<ReportAsset>& report_assets();

}  // namespace laxray

// A gathered report (report_model.h) as text: index.html (XHTML, self-contained apart from the files
// beside it), summary.md (the same sections, shorter captions, the configurations left to index.html),
// and a table as CSV.
//
// Contract: pure functions of the model, no file or registry access. Every name and text from the model
// is escaped in HTML; Markdown and CSV carry it as it is. Captions take their numbers from the model
// and from the constants they describe (statistics.h, report_model.h), never from literals.
#pragma once
#include <string>

#include "evaluate/report_model.h"

namespace dcuprl {

std::string render_html(const ReportModel& model);
std::string render_markdown(const ReportModel& model);

std::string table_html(const ReportTable& table);
std::string table_markdown(const ReportTable& table);
std::string table_csv(const ReportTable& table);  // every cell quoted

}  // namespace dcuprl

#include "evaluate/report.h"

#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/registry.h"
#include "core/registry_records.h"
#include "evaluate/report_figures.h"
#include "evaluate/report_model.h"
#include "evaluate/report_render.h"
#include "evaluate/report_seeds.h"

namespace fs = std::filesystem;

namespace dcuprl {

// Gather, draw, render: the model is read in full before any file is written.
ReportResult write_report(const ReportRequest& req) {
  if (!fs::is_directory(req.runs_dir)) throw InputError("--runs " + req.runs_dir + ": no such folder");
  if (!fs::exists(req.registry_path) && !fs::is_directory(registry_records_dir(req.registry_path))) {
    throw InputError("--registry " + req.registry_path + ": no such file (nor its record folder)");
  }
  if (req.out.empty()) throw InputError("--out is required");
  const Registry registry(req.registry_path);
  fs::create_directories(req.out);
  ReportModel model = gather_report(registry, req);
  return write_report_files(model, req);
}

ReportResult write_report_files(ReportModel& model, const ReportRequest& req) {
  ReportResult result;
  result.evaluations = static_cast<int>(model.evaluations.size());
  result.files = write_report_figures(model, req);
  result.index_html = (fs::path(req.out) / "index.html").string();
  result.summary_md = (fs::path(req.out) / "summary.md").string();
  write_file_atomically(result.index_html, render_html(model));
  result.files.push_back(result.index_html);
  write_file_atomically(result.summary_md, render_markdown(model));
  result.files.push_back(result.summary_md);
  const std::string results = (fs::path(req.out) / "results.json").string();
  write_file_atomically(results, results_json(model));
  result.files.push_back(results);
  result.problems = model.problems;
  return result;
}

}  // namespace dcuprl

#include "evaluate/report_render.h"

#include <algorithm>
#include <sstream>

#include "evaluate/report_seeds.h"
#include "evaluate/svg_plot.h"

namespace dcuprl {

namespace {

std::string g(double v) { return format_number("%g", v); }

// "(2 fixed seeds)", "(2 or 10 fixed seeds)": the periodic evaluation's episode counts of a world's agents.
std::string fixed_seeds(const std::vector<int64_t>& counts) {
  std::string text;
  for (size_t i = 0; i < counts.size(); ++i) text += (i == 0 ? "" : i + 1 == counts.size() ? " or " : ", ") + std::to_string(counts[i]);
  return "(" + text + (text.empty() ? "" : " ") + "fixed seeds)";
}

std::string video_caption(const RenderedEpisode& v) {
  return (v.role == "crash" ? "first crash" : v.role == "success" ? "first success" : "episode") + std::string(", episode ") +
         std::to_string(v.episode) + (v.camera ? "" : " (map only: no frames stored)");
}

// A world's over-seeds section: where a group or a training label has 2 or more seeds (a one-seed report
// has none; results.json still holds its per-seed values).
bool shows_seed_statistics(const WorldSeeds& w) { return !w.table.rows.empty() || !w.curves.empty(); }
bool shows_any(const ReportModel& m) { return std::any_of(m.over_seeds.begin(), m.over_seeds.end(), shows_seed_statistics); }

// What the over-seeds numbers are, from the constants that define them.
std::string seed_statistics_caption() {
  return "One row per method and input with evaluations of 2 or more training seeds, one evaluation a seed (baselines have no "
         "training seed). Over the seeds: the interquartile mean (IQM: scipy's trim_mean(x, 0.25), floor(n/4) seeds cut from each "
         "end, so the mean of 2 or 3 seeds) with its " + g(100 * kBootstrapConfidence) + "% stratified bootstrap interval (percentile "
         "method, " + std::to_string(kBootstrapReplicates) + " replicates, bootstrap seed " + std::to_string(kReportBootstrapSeed) +
         "; rliable, Agarwal et al. 2021). These intervals cover the spread between training seeds, which the Wilson intervals "
         "above do not; with few seeds they are wide. P(" + kImprovementReference + " improves): the probability that a " +
         kImprovementReference + " seed's moving success exceeds one of this group's (all pairs, ties counted half), with its "
         "stratified independent bootstrap interval.";
}

const char kPaperTableCaption[] =
    "The paper's numbers, not these runs': 1,000 deterministic test episodes of one agent per method at the paper's scale "
    "(100,000 steps on env 1, about 300,000 on env 2; the paper's reward, 1,000-step episodes), success without a crash. "
    "The tables above are this project's reduced runs (their header), over training seeds.";

std::string seed_curves_caption() {
  return "The periodic deterministic evaluation's success fraction during training (successes / episodes): at each step "
         "every seed has, the IQM over training seeds with its " + g(100 * kBootstrapConfidence) + "% stratified bootstrap "
         "interval, drawn as the table's are.";
}

void html_seed_statistics(const ReportModel& m, std::ostringstream& h) {
  for (const WorldSeeds& w : m.over_seeds) {
    if (!shows_seed_statistics(w)) continue;
    h << "<h2>Over training seeds (rliable) on " << xml_escape(w.world) << "</h2>\n";
    if (!w.table.rows.empty()) {
      h << "<p>" << xml_escape(seed_statistics_caption()) << "</p>\n" << table_html(w.table) << "<p><img src=\"" << w.svg
        << "\" alt=\"moving success over training seeds on " << xml_escape(w.world) << "\"/><br/>Dots: each training seed's "
        << "moving success; bar: the IQM (thick tick) and its " << g(100 * kBootstrapConfidence) << "% interval.</p>\n";
    }
    if (!w.curves.empty()) {
      h << "<p><img src=\"" << w.curves_svg << "\" alt=\"success over training seeds during training on " << xml_escape(w.world)
        << "\"/><br/>" << xml_escape(seed_curves_caption()) << "</p>\n";
    }
    if (!w.notes.empty()) {
      h << "<ul>\n";
      for (const std::string& n : w.notes) h << "<li>" << xml_escape(n) << "</li>\n";
      h << "</ul>\n";
    }
  }
  if (!shows_any(m)) return;
  h << "<p>Machine-readable, per seed and per group: <a href=\"results.json\">results.json</a></p>\n<h3>The paper's Table I, for "
    << "comparison</h3>\n<p>" << xml_escape(kPaperTableCaption) << "</p>\n" << table_html(paper_table_one());
}

void markdown_seed_statistics(const ReportModel& m, std::ostringstream& md) {
  for (const WorldSeeds& w : m.over_seeds) {
    if (!shows_seed_statistics(w)) continue;
    md << "## Over training seeds (rliable) on " << w.world << "\n\n";
    if (!w.table.rows.empty()) {
      md << seed_statistics_caption() << "\n\n" << table_markdown(w.table) << "\n![moving success over training seeds on "
         << w.world << "](" << w.svg << ")\n\n";
    }
    if (!w.curves.empty()) md << "![success over training seeds during training on " << w.world << "](" << w.curves_svg << ") "
                              << seed_curves_caption() << "\n\n";
    for (const std::string& n : w.notes) md << "- " << n << "\n";
    if (!w.notes.empty()) md << "\n";
  }
  if (!shows_any(m)) return;
  md << "Machine-readable, per seed and per group: results.json\n\n### The paper's Table I, for comparison\n\n" << kPaperTableCaption
     << "\n\n" << table_markdown(paper_table_one()) << "\n";
}

const char* kStyle =
    "<style>body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em}"
    "table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #ccc;padding:3px 7px;font-size:13px}"
    "th{background:#f0f0f0}.problem{background:#fde2e2;border:1px solid #d62728;padding:0.5em 1em}"
    "img{max-width:100%;border:1px solid #ddd;margin:4px}pre{font-size:11px;background:#f7f7f7;overflow-x:auto}"
    ".scroll{overflow-x:auto;max-width:100%}"
    "figure.video{display:inline-block;vertical-align:top;margin:4px 8px 12px 0;max-width:420px;font-size:12px}"
    "figure.video img{width:416px;margin:0}</style>\n";

void html_head(const ReportModel& m, std::ostringstream& h) {
  h << "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n<title>"
    << xml_escape(m.title) << "</title>\n" << kStyle << "</head>\n<body>\n<h1>" << xml_escape(m.title) << "</h1>\n<p>"
    << xml_escape(m.scale) << "</p>\n<p>Written " << xml_escape(m.written_at) << " by evaluate " << xml_escape(m.revision)
    << " from " << xml_escape(m.source) << ". Success: the step limit reached without "
    << "a crash. Moving success: a success with a path of at least " << g(kMovingSuccessPathM) << " m (the reward pays for "
    << "staying alive, so hovering can score 100%).</p>\n";
  if (!m.problems.empty()) {
    h << "<div class=\"problem\"><p><b>" << m.problems.size() << " problem(s): these runs did not finish or their files are "
      << "missing; numbers from them are incomplete.</b></p>\n<ul>\n";
    for (const auto& p : m.problems) h << "<li>" << xml_escape(p) << "</li>\n";
    h << "</ul></div>\n";
  }
}

void html_results_and_curves(const ReportModel& m, std::ostringstream& h) {
  if (m.results.empty()) h << "<p>No evaluations in this folder.</p>\n";
  for (const WorldResults& r : m.results) {
    h << "<h2>Results on " << xml_escape(r.world) << "</h2>\n" << table_html(r.table) << "<p>CSV: <a href=\"" << r.csv << "\">"
      << r.csv << "</a></p>\n";
  }
  html_seed_statistics(m, h);
  if (m.curves.empty()) return;
  h << "<h2>Learning curves</h2>\n";
  for (const WorldCurves& c : m.curves) {
    h << "<p><img src=\"" << c.svg << "\" alt=\"learning curves on " << xml_escape(c.world) << "\"/><br/>Solid: return of the "
      << "training episodes (stochastic policy; moving average of " << kTrainingReturnAverageEpisodes << " episodes, plotted at "
      << "the step each ended); dashed with dots: mean return of the periodic deterministic evaluation "
      << fixed_seeds(c.eval_episodes) << ". CSV: <a href=\"" << c.csv << "\">" << c.csv << "</a></p>\n";
  }
}

bool has_maps(const ReportModel& m) {
  return std::any_of(m.evaluations.begin(), m.evaluations.end(), [](const ReportEvaluation& e) { return !e.map_svg.empty(); });
}

void html_maps(const ReportModel& m, std::ostringstream& h) {
  if (!has_maps(m)) return;  // results kept without their episodes
  h << "<h2>Trajectory maps</h2>\n";
  for (const ReportEvaluation& e : m.evaluations) {
    if (e.map_svg.empty()) continue;
    const std::string what = e.label + " on " + e.world;
    h << "<p><img src=\"" << e.map_svg << "\" alt=\"" << xml_escape(what) << "\"/><br/>Crash points: <a href=\""
      << e.map_crashes_csv << "\">" << e.map_crashes_csv << "</a></p>\n";
    for (const RenderedEpisode& v : e.videos) {
      h << "<figure class=\"video\"><a href=\"" << v.path << "\"><img src=\"" << v.poster << "\" alt=\""
        << xml_escape(what + ": " + video_caption(v)) << "\"/></a><figcaption>" << xml_escape(what + ", " + video_caption(v))
        << ": <a href=\"" << v.path << "\">video</a> (" << v.frames << " frames at " << format_number("%.3g", v.fps)
        << " frames/s, real time; still: its last frame)</figcaption></figure>\n";
    }
  }
}

constexpr const char* kJobTimesCaption =
    "Each kind of job (a job's name without its training seed) over the parts' manifests (jobs_s): the wall "
    "seconds the workflow recorded, as the jobs shared the machine's cores; a job shared by the parts (collection, "
    "depth) counted once; a job resumed after an interrupt counts its last invocation only.";

void html_depth_and_runs(const ReportModel& m, std::ostringstream& h) {
  h << "<h2>Depth quality</h2>\n";
  for (const std::string& note : m.depth_training) h << "<p>" << xml_escape(note) << "</p>\n";
  if (m.depth.rows.empty()) {
    h << "<p>No depth evaluation in this folder.</p>\n";
  } else {
    h << table_html(m.depth);
  }
  for (const std::string& line : m.depth_notes) h << "<p>" << xml_escape(line) << "</p>\n";
  for (const DepthSamples& s : m.depth_samples) {
    h << "<p>Sample frames, each row RGB | ground truth | prediction:<br/><img src=\"" << s.name << "\" alt=\"depth samples\"/></p>\n";
  }
  h << "<h2>Runs</h2>\n" << table_html(m.runs) << "<p>Revisions: ";
  for (const auto& r : m.revisions) h << xml_escape(r) << " ";
  h << "</p>\n";
  if (!m.job_times.rows.empty()) h << "<h3>Time per job</h3>\n<p>" << kJobTimesCaption << "</p>\n" << table_html(m.job_times);
  h << "<h3>Configurations</h3>\n";
  for (const RunConfiguration& c : m.configurations) {
    h << "<details><summary>#" << c.id << " " << xml_escape(c.stage_and_name) << "</summary><pre>" << xml_escape(c.config_text)
      << "</pre></details>\n";
  }
}

void markdown_sections(const ReportModel& m, std::ostringstream& md) {
  for (const WorldResults& r : m.results) {
    md << "## Results on " << r.world << "\n\n" << table_markdown(r.table) << "\nCSV: " << r.csv << "\n\n";
  }
  markdown_seed_statistics(m, md);
  if (!m.curves.empty()) md << "## Learning curves\n\n";
  for (const WorldCurves& c : m.curves) {
    md << "![learning curves on " << c.world << "](" << c.svg << ")\n\nSolid: training episodes (moving average of "
       << kTrainingReturnAverageEpisodes << "); dashed: periodic deterministic evaluation. CSV: " << c.csv << "\n\n";
  }
  if (has_maps(m)) md << "## Trajectory maps\n\n";
  for (const ReportEvaluation& e : m.evaluations) {
    if (e.map_svg.empty()) continue;
    md << "![" << e.label << " on " << e.world << "](" << e.map_svg << ") (crash points: " << e.map_crashes_csv << ")\n\n";
    for (const RenderedEpisode& v : e.videos) {
      md << "- " << e.label << " on " << e.world << ", " << video_caption(v) << ": [video](" << v.path << "), still !["
         << video_caption(v) << "](" << v.poster << ")\n";
    }
    if (!e.videos.empty()) md << "\n";
  }
  md << "## Depth quality\n\n";
  for (const std::string& note : m.depth_training) md << note << "\n\n";
  if (m.depth.rows.empty()) {
    md << "No depth evaluation in this folder.\n\n";
  } else {
    md << table_markdown(m.depth) << "\n";
  }
  for (const std::string& line : m.depth_notes) md << line << "\n\n";
  for (const DepthSamples& s : m.depth_samples) {
    md << "Sample frames (RGB | ground truth | prediction): ![depth samples](" << s.name << ")\n\n";
  }
  md << "## Runs\n\n" << table_markdown(m.runs) << "\nConfigurations of every run: index.html.\n";
  if (!m.job_times.rows.empty()) md << "\n### Time per job\n\n" << kJobTimesCaption << "\n\n" << table_markdown(m.job_times);
}

}  // namespace

std::string render_html(const ReportModel& m) {
  std::ostringstream h;
  html_head(m, h);
  html_results_and_curves(m, h);
  html_maps(m, h);
  html_depth_and_runs(m, h);
  h << "</body>\n</html>\n";
  return h.str();
}

std::string render_markdown(const ReportModel& m) {
  std::ostringstream md;
  md << "# " << m.title << "\n\n" << m.scale << "\n\nWritten " << m.written_at << " from " << m.source
     << ". Success: the step limit reached without a crash; moving success: a success with a path >= "
     << g(kMovingSuccessPathM) << " m.\n\n";
  if (!m.problems.empty()) {
    md << "**" << m.problems.size() << " problem(s):** these runs did not finish or their files are missing.\n\n";
    for (const auto& p : m.problems) md << "- " << p << "\n";
    md << "\n";
  }
  if (m.results.empty()) md << "No evaluations in this folder.\n\n";
  markdown_sections(m, md);
  return md.str();
}

std::string table_html(const ReportTable& t) {
  std::ostringstream o;
  o << "<div class=\"scroll\"><table>\n<tr>";
  for (const auto& h : t.header) o << "<th>" << xml_escape(h) << "</th>";
  o << "</tr>\n";
  for (const auto& r : t.rows) {
    o << "<tr>";
    for (const auto& c : r) o << "<td>" << xml_escape(c) << "</td>";
    o << "</tr>\n";
  }
  o << "</table></div>\n";  // a wide table scrolls on its own, not the page
  return o.str();
}

std::string table_markdown(const ReportTable& t) {
  std::ostringstream o;
  o << "|";
  for (const auto& h : t.header) o << " " << h << " |";
  o << "\n|";
  for (size_t i = 0; i < t.header.size(); ++i) o << "---|";
  o << "\n";
  for (const auto& r : t.rows) {
    o << "|";
    for (const auto& c : r) o << " " << c << " |";
    o << "\n";
  }
  return o.str();
}

std::string table_csv(const ReportTable& t) {
  std::string csv;
  for (size_t i = 0; i < t.header.size(); ++i) csv += (i ? "," : "") + std::string("\"") + t.header[i] + "\"";
  csv += "\n";
  for (const auto& r : t.rows) {
    for (size_t i = 0; i < r.size(); ++i) csv += (i ? "," : "") + std::string("\"") + r[i] + "\"";
    csv += "\n";
  }
  return csv;
}

}  // namespace dcuprl

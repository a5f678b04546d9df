// The report's renderers on a model made by hand: every section in Markdown, HTML escaped and captions
// taking their numbers from the model, an empty model, CSV quoting, the figures' file names.
#include <gtest/gtest.h>

#include <string>

#include "evaluate/report_figures.h"
#include "evaluate/report_model.h"
#include "evaluate/report_render.h"
#include "evaluate/statistics.h"
#include "evaluate/svg_plot.h"

using namespace dcuprl;

namespace {

ReportModel hand_made_model() {
  ReportModel m;
  m.title = "Depth-CUPRL report: runs/t";
  m.registry_path = "runs/registry.sqlite";
  m.source = m.registry_path;
  m.written_at = "2026-01-02T03:04:05Z";
  m.revision = "abc123";
  m.scale = "Profile: t.";
  m.problems = {"collect run #3 (x) is failed"};
  m.results.push_back({"w<1>", {{"method", "note"}, {{"circle", "a & b"}}}, "results_w_1_.csv"});
  WorldCurves curves;
  curves.world = "w<1>";
  curves.eval_episodes = {2, 5};
  curves.svg = "curves_w.svg";
  curves.csv = "curves_w.csv";
  m.curves.push_back(curves);
  ReportEvaluation e;
  e.label = "circle";
  e.world = "w<1>";
  e.map_svg = "map_w_circle.svg";
  e.map_crashes_csv = "map_w_circle_crashes.csv";
  RenderedEpisode v;
  v.episode = 4;
  v.role = "crash";
  v.path = "videos/w_circle/episode_4_crash.mp4";
  v.poster = "videos/w_circle/episode_4_crash.png";
  v.frames = 12;
  v.fps = 5;
  v.camera = true;
  e.videos.push_back(v);
  m.evaluations.push_back(e);
  m.depth_notes = {"PoseNet (#9) <ATE>"};
  m.runs = {{"id", "stage"}, {{"3", "collect"}}};
  m.configurations.push_back({3, "collect x", "{}"});
  return m;
}

}  // namespace

TEST(ReportRender, MarkdownHasEverySectionOfTheModel) {
  const std::string md = render_markdown(hand_made_model());
  EXPECT_EQ(md.rfind("# Depth-CUPRL report: runs/t\n\nProfile: t.\n\nWritten 2026-01-02T03:04:05Z from runs/registry.sqlite.", 0), 0u) << md;
  EXPECT_NE(md.find("a path >= " + format_number("%g", kMovingSuccessPathM) + " m."), std::string::npos);
  EXPECT_NE(md.find("**1 problem(s):**"), std::string::npos);
  EXPECT_NE(md.find("- collect run #3 (x) is failed\n"), std::string::npos);
  EXPECT_NE(md.find("## Results on w<1>\n\n| method | note |\n|---|---|\n| circle | a & b |\n\nCSV: results_w_1_.csv\n"), std::string::npos) << md;
  EXPECT_NE(md.find("(moving average of " + std::to_string(kTrainingReturnAverageEpisodes) + ")"), std::string::npos);
  EXPECT_NE(md.find("![circle on w<1>](map_w_circle.svg) (crash points: map_w_circle_crashes.csv)"), std::string::npos);
  EXPECT_NE(md.find("- circle on w<1>, first crash, episode 4: [video](videos/w_circle/episode_4_crash.mp4)"), std::string::npos) << md;
  EXPECT_NE(md.find("No depth evaluation in this folder.\n\nPoseNet (#9) <ATE>\n\n"), std::string::npos) << md;
  EXPECT_EQ(md.find("No evaluations in this folder."), std::string::npos);
  EXPECT_NE(md.find("| 3 | collect |"), std::string::npos);
}

TEST(ReportRender, HtmlEscapesAndTakesCaptionNumbersFromTheModel) {
  const std::string html = render_html(hand_made_model());
  EXPECT_EQ(html.rfind("<!DOCTYPE html>\n", 0), 0u);
  EXPECT_NE(html.find("<h2>Results on w&lt;1&gt;</h2>"), std::string::npos);
  EXPECT_NE(html.find("<td>a &amp; b</td>"), std::string::npos);
  EXPECT_NE(html.find("<p>PoseNet (#9) &lt;ATE&gt;</p>"), std::string::npos);
  EXPECT_EQ(html.find("w<1>"), std::string::npos) << "unescaped text in the HTML";
  EXPECT_NE(html.find("periodic deterministic evaluation (2 or 5 fixed seeds)."), std::string::npos);
  EXPECT_NE(html.find("a path of at least " + format_number("%g", kMovingSuccessPathM) + " m"), std::string::npos);
  EXPECT_NE(html.find("12 frames at 5 frames/s"), std::string::npos);
  EXPECT_NE(html.find("<details><summary>#3 collect x</summary><pre>{}</pre></details>"), std::string::npos);
  EXPECT_NE(html.find("by evaluate abc123 from runs/registry.sqlite"), std::string::npos);
  EXPECT_EQ(html.substr(html.size() - 16), "</body>\n</html>\n");
}

TEST(ReportRender, AnEmptyModelSaysWhatIsMissing) {
  ReportModel m;
  m.title = "t";
  const std::string html = render_html(m), md = render_markdown(m);
  for (const std::string* text : {&html, &md}) {
    EXPECT_NE(text->find("No evaluations in this folder."), std::string::npos);
    EXPECT_NE(text->find("No depth evaluation in this folder."), std::string::npos);
    EXPECT_EQ(text->find("problem(s)"), std::string::npos);
    EXPECT_EQ(text->find("Learning curves"), std::string::npos);
  }
}

TEST(ReportRender, CsvQuotesEveryCell) {
  EXPECT_EQ(table_csv({{"a", "b"}, {{"1", "x, y"}, {"2", ""}}}), "\"a\",\"b\"\n\"1\",\"x, y\"\n\"2\",\"\"\n");
}

TEST(ReportRender, EveryEvaluationGetsFilesOfItsOwn) {
  // Two seeds of one method (one label), the same agent on ground truth, and another world.
  std::vector<ReportEvaluation> evals(4);
  evals[0].world = evals[1].world = evals[2].world = "stage1", evals[3].world = "stage2";
  evals[0].label = evals[1].label = evals[3].label = "depth_cuprl", evals[2].label = "depth_cuprl_on_groundtruth";
  for (size_t i = 0; i < evals.size(); ++i) evals[i].run_id = static_cast<int64_t>(10 + i);
  EXPECT_EQ(evaluation_file_stems(evals), (std::vector<std::string>{"stage1_depth_cuprl", "stage1_depth_cuprl_run11",
                                                                     "stage1_depth_cuprl_on_groundtruth", "stage2_depth_cuprl"}));
}

TEST(ReportRender, OverSeedsSectionOnlyWhereAGroupHasTwoSeeds) {
  ReportModel m = hand_made_model();
  WorldSeeds w;
  w.world = "w<1>";
  w.notes = {"curl_rgb (RGB): one training seed (1), no statistics over seeds"};
  m.over_seeds.push_back(w);
  EXPECT_EQ(render_markdown(m).find("Over training seeds"), std::string::npos) << "no group of 2 or more seeds";
  m.over_seeds[0].table = {{"method", "seeds"}, {{"depth_cuprl", "3"}}};
  m.over_seeds[0].svg = "seeds_w_1_.svg";
  const std::string md = render_markdown(m), html = render_html(m);
  EXPECT_NE(md.find("## Over training seeds (rliable) on w<1>\n\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| depth_cuprl | 3 |"), std::string::npos);
  EXPECT_NE(md.find("- curl_rgb (RGB): one training seed (1)"), std::string::npos);
  EXPECT_LT(md.find("Over training seeds"), md.find("## Learning curves"));
  EXPECT_NE(html.find("<h2>Over training seeds (rliable) on w&lt;1&gt;</h2>"), std::string::npos);
  EXPECT_NE(html.find("<img src=\"seeds_w_1_.svg\""), std::string::npos);
  EXPECT_NE(html.find("<a href=\"results.json\">"), std::string::npos);
  EXPECT_EQ(html.find("w<1>"), std::string::npos) << "unescaped text in the HTML";
}

TEST(SvgPlot, IntervalPlotDrawsEverySeedAndLinesDrawTheirBands) {
  const std::string svg = interval_plot_svg("t", "y", {{"a<b", "#111111", {10, 20, 30}, 20, 10, 30}, {"c", "#222222", {5, 5}, 5, 5, 5}}, 0, 100);
  size_t circles = 0;
  for (size_t at = svg.find("<circle"); at != std::string::npos; at = svg.find("<circle", at + 1)) ++circles;
  EXPECT_EQ(circles, 5u);
  EXPECT_NE(svg.find(">a&lt;b</text>"), std::string::npos);
  EXPECT_EQ(svg.find("a<b"), std::string::npos);
  // y from 0 to 100 over 260 px below y = 34: the estimate 20 at 34 + 260 * 0.8.
  EXPECT_NE(svg.find("y1=\"242.00\""), std::string::npos) << svg;
  PlotSeries banded{"iqm", "#333333", {0, 1}, {0.5, 0.6}, false, true, {0.4, 0.5}, {0.6, 0.7}};
  EXPECT_NE(line_plot_svg("t", "x", "y", {banded}).find("<polygon"), std::string::npos);
  banded.lo.clear(), banded.hi.clear();
  EXPECT_EQ(line_plot_svg("t", "x", "y", {banded}).find("<polygon"), std::string::npos);
}

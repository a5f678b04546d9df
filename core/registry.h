// The run registry `runs/registry.sqlite` (DESIGN.md, schema v1): one row per stage run, with its metrics,
// inputs and artifacts. A `--resume` continues the same row. Two ways of recording, chosen when it opens
// (choose_registry_mode, said in the log):
// - direct, on a local file system: the file itself in WAL mode, so readers (reports) never block a writer;
// - records, on a network file system (NFS, Lustre, GPFS, CIFS, FUSE), where WAL and byte-range locks do
//   not hold: the file is only read, whole, into memory; each process appends its writes to a record file
//   of its own (core/registry_records.h) and reads see the file plus every record file's lines. `registry
//   fold` (one writer) writes them into the file, a new copy renamed in place; folding twice adds nothing.
#pragma once
#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

struct sqlite3;

namespace dcuprl {

constexpr int kRegistrySchemaVersion = 1;

struct RunRecord {
  int64_t id = 0;
  std::string stage, name, config_json, git_rev, host, status, started_at, finished_at;
};

struct EpisodeRow {
  int64_t episode = 0, seed = 0, steps = 0;
  bool success = false, crashed = false;
  double episode_return = 0, path_length_m = 0, min_clearance_m = 0;
};

struct ArtifactRecord {
  std::string kind, path, sha256;
  int64_t bytes = 0;
};

// One point of a metric's series: the step it was recorded at and its value.
struct MetricPoint {
  int64_t step = 0;
  double value = 0;
};

// One row of depth_metrics: a depth_eval run's errors for one predictor, pixel split and scaling.
struct DepthMetricsRow {
  std::string data, predictor, split, scaling;
  double abs_rel = 0, sq_rel = 0, rmse = 0, rmse_log = 0, a1 = 0, a2 = 0, a3 = 0;
};

enum class RegistryMode { direct, records };

struct RegistryModeChoice {
  RegistryMode mode = RegistryMode::direct;
  std::string reason;  // for the log: the file system, or what forced the mode
};

// DCUPRL_REGISTRY_MODE=direct|records forces one; otherwise records where the registry's record folder
// exists (once recorded that way, always: a copy renamed in place would lose direct writes) or where
// statfs calls the registry's file system a network one, else direct.
RegistryModeChoice choose_registry_mode(const std::string& path);

class RecordWriter;

// What one fold did (Registry::fold_into_file).
struct FoldSummary {
  int64_t record_files = 0, lines_folded = 0, runs = 0;
};

// The text SQLite gives a REAL (15 significant digits, ".0" on whole numbers): files that printed
// registry values read as text keep printing them this way.
std::string sqlite_real_text(double value);

class Registry {
 public:
  explicit Registry(const std::string& path);  // creates or migrates; throws InputError naming the file
  ~Registry();  // records mode: the record file is synced and renamed to its final name
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;

  const std::string& path() const { return path_; }
  RegistryMode mode() const { return mode_; }
  int schema_version() const;
  // Record lines that are in this view but not yet in the file (0 in direct mode).
  int64_t unfolded_lines() const { return unfolded_lines_; }
  // Records mode: writes this view (the file and every record line, this process's writes included) as
  // the registry file: a new copy, synced, renamed over the old. Direct mode: nothing to do.
  FoldSummary fold_into_file();

  // A new row, or with `resume` the newest row of the same stage and name (its status set back to running).
  int64_t start_run(const std::string& stage, const std::string& name, const std::string& config_json,
                    bool resume, const std::string& libtorch = "", const std::string& blas = "");
  void finish_run(int64_t run_id, const std::string& status);  // finished | failed | interrupted
  // A run recorded after the fact, whole (the workflow's own row): stage, name, config, git_rev, host,
  // status and both times as given.
  int64_t add_completed_run(const RunRecord& r);
  // A run killed between its output's final rename and its last registry write left its newest row
  // running (or interrupted) beside a complete output: records the output as its artifact (when missing),
  // calls `record_rest` with the row (what else the run records at its end, e.g. summary metrics; called
  // only when the row was not finished) and marks the row finished. Returns the row, or 0 when the
  // registry has none for this stage and name.
  int64_t settle_completed_run(const std::string& stage, const std::string& name, const std::string& kind,
                               const std::string& output_path,
                               const std::function<void(int64_t run_id)>& record_rest = {});

  void add_metric(int64_t run_id, int64_t step, const std::string& key, double value);
  // A resumed run goes on from its checkpoint at `step`: what the killed run recorded after it goes.
  void remove_metrics_after(int64_t run_id, int64_t step);
  // A metric a run records once, whenever it (re)starts: replaces the row of the same step and key.
  void set_metric(int64_t run_id, int64_t step, const std::string& key, double value);
  void add_artifact(int64_t run_id, const ArtifactRecord& artifact);  // replaces same run, kind, path
  // The artifact record of a file on disk (sha256 and size computed here); returns its sha256.
  std::string add_file_artifact(int64_t run_id, const std::string& kind, const std::string& path);
  // Runs body and records how the run ended: finished, interrupted (an Interrupted exception) or failed
  // (any other exception, rethrown).
  void record_run(int64_t run_id, const std::function<void()>& body);
  // Runs body (what a stage does between start_run and record_run: its folders, its CSV files): an
  // exception marks the row failed and propagates; otherwise the row stays running.
  void guard_run(int64_t run_id, const std::function<void()>& body);
  // Replaces the run's input of the same path (a resumed run records its inputs again).
  void add_input(int64_t run_id, int64_t input_run_id, const std::string& path, const std::string& sha256);

  RunRecord run(int64_t run_id) const;
  std::vector<RunRecord> runs(const std::string& stage = "") const;
  std::vector<ArtifactRecord> artifacts(int64_t run_id) const;
  // The newest run that produced an artifact at this path, or 0.
  int64_t run_of_artifact(const std::string& path) const;

  // Replaces the run's rows of the same episode indices (a resumed evaluation writes a block again).
  void add_episodes(int64_t run_id, const std::vector<EpisodeRow>& rows);
  std::vector<EpisodeRow> episodes(int64_t run_id) const;

  // A metric's points in step order (recording order within a step).
  std::vector<MetricPoint> metric_series(int64_t run_id, const std::string& key) const;
  // The runs of `stage` that are inputs of another run of the same stage (evaluate: the shards that
  // `evaluate merge` joined), in id order, each once.
  std::vector<int64_t> inputs_within_stage(const std::string& stage) const;

  void add_depth_metrics(int64_t run_id, const DepthMetricsRow& row);
  std::vector<DepthMetricsRow> depth_metrics(int64_t run_id) const;  // in the order they were added

  void exec(const std::string& sql);  // schema work and tests; never SQL built from values (records mode: the view only)
  // Read-only SQL for tests and checks: each row's columns as text (NULL as ""). Values go in typed
  // methods above with bound parameters, never into the SQL text.
  std::vector<std::vector<std::string>> query(const std::string& sql) const;

 private:
  void open_file();
  void open_view();
  void create_schema();
  // Applies the record files' lines that the database does not hold yet, each file in one transaction.
  void fold_record_files();
  void fold_record_file(const std::string& key, const std::vector<nlohmann::json>& lines, int64_t done, bool complete);
  int64_t insert_run(const RunRecord& r, const std::string& libtorch, const std::string& blas);
  void reopen_run(int64_t run_id, const std::string& git_rev, const std::string& host);
  void finish_run_at(int64_t run_id, const std::string& status, const std::string& at);
  void insert_metric(int64_t run_id, int64_t step, const std::string& key, double value);
  int64_t newest_run(const std::string& stage, const std::string& name) const;  // 0: none
  // Records mode: appends a record about run_id (its handle in this process's record file).
  void record(int64_t run_id, nlohmann::json op);
  bool recording() const { return records_ != nullptr; }

  std::string path_;
  RegistryMode mode_ = RegistryMode::direct;
  sqlite3* db_ = nullptr;
  std::unique_ptr<RecordWriter> records_;
  std::map<int64_t, int64_t> handle_of_run_;  // this view's run id -> handle in this process's records
  int64_t unfolded_lines_ = 0, record_files_folded_ = 0, own_lines_in_file_ = 0;
};

}  // namespace dcuprl

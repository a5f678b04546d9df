#include "core/registry.h"

#include <sqlite3.h>

#include <filesystem>
#include <limits>

#include "core/atomic_file.h"
#include "core/build_info.h"
#include "core/error.h"
#include "core/sha256.h"

namespace dcuprl {
namespace {

const char* kSchemaV1 = R"sql(
CREATE TABLE IF NOT EXISTS runs(
  id INTEGER PRIMARY KEY AUTOINCREMENT, stage TEXT NOT NULL, name TEXT NOT NULL, config_json TEXT,
  git_rev TEXT, host TEXT, libtorch TEXT, blas TEXT, started_at TEXT, finished_at TEXT, status TEXT);
CREATE INDEX IF NOT EXISTS runs_stage_name ON runs(stage, name);
CREATE TABLE IF NOT EXISTS run_inputs(run_id INTEGER NOT NULL REFERENCES runs(id), input_run_id INTEGER,
  path TEXT, sha256 TEXT);
CREATE TABLE IF NOT EXISTS metrics(run_id INTEGER NOT NULL REFERENCES runs(id), step INTEGER, key TEXT,
  value REAL);
CREATE INDEX IF NOT EXISTS metrics_run_key ON metrics(run_id, key);
CREATE TABLE IF NOT EXISTS artifacts(run_id INTEGER NOT NULL REFERENCES runs(id), kind TEXT, path TEXT,
  sha256 TEXT, bytes INTEGER, UNIQUE(run_id, kind, path));
CREATE TABLE IF NOT EXISTS episodes(run_id INTEGER NOT NULL REFERENCES runs(id), episode INTEGER, seed INTEGER,
  success INTEGER, crashed INTEGER, steps INTEGER, return REAL, path_length_m REAL, min_clearance_m REAL);
CREATE TABLE IF NOT EXISTS depth_metrics(run_id INTEGER NOT NULL REFERENCES runs(id), data TEXT,
  predictor TEXT, split TEXT, scaling TEXT, abs_rel REAL, sq_rel REAL, rmse REAL, rmse_log REAL, a1 REAL,
  a2 REAL, a3 REAL);
)sql";

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::string& path) : path_(path) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
      throw RunError(path + ": sqlite: " + sqlite3_errmsg(db));
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement& bind(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.c_str(), -1, SQLITE_TRANSIENT);
    return *this;
  }
  Statement& bind(int i, int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  Statement& bind(int i, double v) {
    sqlite3_bind_double(stmt_, i, v);
    return *this;
  }
  void reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  bool step() {
    int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw RunError(path_ + ": sqlite: " + sqlite3_errmsg(sqlite3_db_handle(stmt_)));
  }
  std::string text(int col) const {
    const unsigned char* t = sqlite3_column_text(stmt_, col);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  int64_t integer(int col) const { return sqlite3_column_int64(stmt_, col); }
  // SQLite stores a NaN as NULL: read back as NaN, not 0.
  double real(int col) const {
    return sqlite3_column_type(stmt_, col) == SQLITE_NULL ? std::numeric_limits<double>::quiet_NaN()
                                                          : sqlite3_column_double(stmt_, col);
  }
  int columns() const { return sqlite3_column_count(stmt_); }

 private:
  sqlite3_stmt* stmt_ = nullptr;
  std::string path_;
};

RunRecord read_run(const Statement& s) {
  RunRecord r;
  r.id = s.integer(0);
  r.stage = s.text(1);
  r.name = s.text(2);
  r.config_json = s.text(3);
  r.git_rev = s.text(4);
  r.host = s.text(5);
  r.status = s.text(6);
  r.started_at = s.text(7);
  r.finished_at = s.text(8);
  return r;
}

const char* kRunColumns = "id, stage, name, config_json, git_rev, host, status, started_at, finished_at";

}  // namespace

std::string sqlite_real_text(double value) {
  char text[64];
  sqlite3_snprintf(sizeof(text), text, "%!.15g", value);  // what SQLite's REAL-to-TEXT conversion writes
  return text;
}

Registry::Registry(const std::string& path) : path_(path) {
  make_parent_dirs(path);
  if (sqlite3_open(path.c_str(), &db_) != SQLITE_OK) {
    std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError(path + ": cannot open run registry: " + msg);
  }
  sqlite3_busy_timeout(db_, 10000);
  try {
    exec("PRAGMA journal_mode=WAL;");
    int version = schema_version();
    if (version > kRegistrySchemaVersion) {
      throw InputError(path + ": run registry schema version " + std::to_string(version) +
                       " is newer than this build's " + std::to_string(kRegistrySchemaVersion));
    }
    if (version < kRegistrySchemaVersion) {
      // Version 0 is an empty file; later versions add their migrations here, one step at a time.
      exec(std::string("BEGIN;") + kSchemaV1 + "PRAGMA user_version=1; COMMIT;");
    }
    // Not a schema change: evaluate replaces episode rows by (run, episode), registries of v1 get it too.
    exec("CREATE INDEX IF NOT EXISTS episodes_run_episode ON episodes(run_id, episode);");
  } catch (const RunError& e) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError(path + ": not a usable run registry (" + e.what() + ")");
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

Registry::~Registry() { sqlite3_close(db_); }

void Registry::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw RunError(path_ + ": sqlite: " + msg);
  }
}

std::vector<std::vector<std::string>> Registry::query(const std::string& sql) const {
  Statement s(db_, sql, path_);
  std::vector<std::vector<std::string>> rows;
  while (s.step()) {
    std::vector<std::string> row;
    for (int c = 0; c < s.columns(); ++c) row.push_back(s.text(c));
    rows.push_back(std::move(row));
  }
  return rows;
}

void Registry::add_episodes(int64_t run_id, const std::vector<EpisodeRow>& rows) {
  exec("BEGIN IMMEDIATE;");
  try {
    Statement del(db_, "DELETE FROM episodes WHERE run_id = ? AND episode = ?;", path_);
    Statement ins(db_, "INSERT INTO episodes(run_id, episode, seed, success, crashed, steps, return, path_length_m, "
                       "min_clearance_m) VALUES(?,?,?,?,?,?,?,?,?);", path_);
    for (const EpisodeRow& r : rows) {
      del.reset();
      del.bind(1, run_id).bind(2, r.episode);
      del.step();
      ins.reset();
      ins.bind(1, run_id).bind(2, r.episode).bind(3, r.seed).bind(4, static_cast<int64_t>(r.success))
          .bind(5, static_cast<int64_t>(r.crashed)).bind(6, r.steps).bind(7, r.episode_return)
          .bind(8, r.path_length_m).bind(9, r.min_clearance_m);
      ins.step();
    }
    exec("COMMIT;");
  } catch (...) {
    exec("ROLLBACK;");
    throw;
  }
}

std::vector<EpisodeRow> Registry::episodes(int64_t run_id) const {
  Statement s(db_, "SELECT episode, seed, success, crashed, steps, return, path_length_m, min_clearance_m FROM episodes "
                   "WHERE run_id = ? ORDER BY episode;", path_);
  s.bind(1, run_id);
  std::vector<EpisodeRow> rows;
  while (s.step()) {
    EpisodeRow r;
    r.episode = s.integer(0);
    r.seed = s.integer(1);
    r.success = s.integer(2) != 0;
    r.crashed = s.integer(3) != 0;
    r.steps = s.integer(4);
    r.episode_return = s.real(5);
    r.path_length_m = s.real(6);
    r.min_clearance_m = s.real(7);
    rows.push_back(r);
  }
  return rows;
}

std::vector<MetricPoint> Registry::metric_series(int64_t run_id, const std::string& key) const {
  Statement s(db_, "SELECT step, value FROM metrics WHERE run_id = ? AND key = ? ORDER BY step, rowid;", path_);
  s.bind(1, run_id).bind(2, key);
  std::vector<MetricPoint> points;
  while (s.step()) points.push_back({s.integer(0), s.real(1)});
  return points;
}

std::vector<int64_t> Registry::inputs_within_stage(const std::string& stage) const {
  Statement s(db_, "SELECT DISTINCT i.input_run_id FROM run_inputs i JOIN runs m ON m.id = i.run_id "
                   "JOIN runs s ON s.id = i.input_run_id WHERE m.stage = ? AND s.stage = ? ORDER BY i.input_run_id;",
              path_);
  s.bind(1, stage).bind(2, stage);
  std::vector<int64_t> ids;
  while (s.step()) ids.push_back(s.integer(0));
  return ids;
}

void Registry::add_depth_metrics(int64_t run_id, const DepthMetricsRow& r) {
  Statement s(db_, "INSERT INTO depth_metrics(run_id, data, predictor, split, scaling, abs_rel, sq_rel, rmse, rmse_log, "
                   "a1, a2, a3) VALUES(?,?,?,?,?,?,?,?,?,?,?,?);", path_);
  s.bind(1, run_id).bind(2, r.data).bind(3, r.predictor).bind(4, r.split).bind(5, r.scaling).bind(6, r.abs_rel)
      .bind(7, r.sq_rel).bind(8, r.rmse).bind(9, r.rmse_log).bind(10, r.a1).bind(11, r.a2).bind(12, r.a3);
  s.step();
}

std::vector<DepthMetricsRow> Registry::depth_metrics(int64_t run_id) const {
  Statement s(db_, "SELECT data, predictor, split, scaling, abs_rel, sq_rel, rmse, rmse_log, a1, a2, a3 FROM depth_metrics "
                   "WHERE run_id = ? ORDER BY rowid;", path_);
  s.bind(1, run_id);
  std::vector<DepthMetricsRow> rows;
  while (s.step()) {
    rows.push_back({s.text(0), s.text(1), s.text(2), s.text(3), s.real(4), s.real(5), s.real(6), s.real(7), s.real(8),
                    s.real(9), s.real(10)});
  }
  return rows;
}

int Registry::schema_version() const {
  Statement s(db_, "PRAGMA user_version;", path_);
  return s.step() ? static_cast<int>(s.integer(0)) : 0;
}

int64_t Registry::start_run(const std::string& stage, const std::string& name, const std::string& config_json,
                            bool resume, const std::string& libtorch, const std::string& blas) {
  if (resume) {
    Statement find(db_, "SELECT id FROM runs WHERE stage=? AND name=? ORDER BY id DESC LIMIT 1;", path_);
    find.bind(1, stage).bind(2, name);
    if (find.step()) {
      int64_t id = find.integer(0);
      Statement upd(db_, "UPDATE runs SET status='running', finished_at=NULL, git_rev=?, host=? WHERE id=?;", path_);
      upd.bind(1, git_revision()).bind(2, host_name()).bind(3, id);
      upd.step();
      return id;
    }
  }
  Statement ins(db_,
                "INSERT INTO runs(stage, name, config_json, git_rev, host, libtorch, blas, started_at, status) "
                "VALUES(?,?,?,?,?,?,?,?,'running');",
                path_);
  ins.bind(1, stage).bind(2, name).bind(3, config_json).bind(4, git_revision()).bind(5, host_name());
  ins.bind(6, libtorch).bind(7, blas).bind(8, utc_timestamp());
  ins.step();
  return sqlite3_last_insert_rowid(db_);
}

void Registry::finish_run(int64_t run_id, const std::string& status) {
  Statement s(db_, "UPDATE runs SET status=?, finished_at=? WHERE id=?;", path_);
  s.bind(1, status).bind(2, utc_timestamp()).bind(3, run_id);
  s.step();
}

int64_t Registry::settle_completed_run(const std::string& stage, const std::string& name, const std::string& kind,
                                       const std::string& output_path,
                                       const std::function<void(int64_t run_id)>& record_rest) {
  Statement find(db_, "SELECT id, status FROM runs WHERE stage=? AND name=? ORDER BY id DESC LIMIT 1;", path_);
  find.bind(1, stage).bind(2, name);
  if (!find.step()) return 0;
  const int64_t id = find.integer(0);
  if (find.text(1) == "finished") return id;
  bool recorded = false;
  for (const ArtifactRecord& a : artifacts(id)) recorded = recorded || (a.kind == kind && a.path == output_path);
  if (!recorded) add_file_artifact(id, kind, output_path);
  if (record_rest) record_rest(id);
  finish_run(id, "finished");
  return id;
}

void Registry::add_metric(int64_t run_id, int64_t step, const std::string& key, double value) {
  Statement s(db_, "INSERT INTO metrics(run_id, step, key, value) VALUES(?,?,?,?);", path_);
  s.bind(1, run_id).bind(2, step).bind(3, key).bind(4, value);
  s.step();
}

void Registry::remove_metrics_after(int64_t run_id, int64_t step) {
  Statement s(db_, "DELETE FROM metrics WHERE run_id=? AND step>?;", path_);
  s.bind(1, run_id).bind(2, step);
  s.step();
}

void Registry::set_metric(int64_t run_id, int64_t step, const std::string& key, double value) {
  Statement del(db_, "DELETE FROM metrics WHERE run_id=? AND step=? AND key=?;", path_);
  del.bind(1, run_id).bind(2, step).bind(3, key);
  del.step();
  add_metric(run_id, step, key, value);
}

void Registry::add_artifact(int64_t run_id, const ArtifactRecord& a) {
  Statement s(db_, "INSERT OR REPLACE INTO artifacts(run_id, kind, path, sha256, bytes) VALUES(?,?,?,?,?);", path_);
  s.bind(1, run_id).bind(2, a.kind).bind(3, a.path).bind(4, a.sha256).bind(5, a.bytes);
  s.step();
}

std::string Registry::add_file_artifact(int64_t run_id, const std::string& kind, const std::string& path) {
  const std::string sha = sha256_file(path);
  add_artifact(run_id, {kind, path, sha, static_cast<int64_t>(std::filesystem::file_size(path))});
  return sha;
}

void Registry::record_run(int64_t run_id, const std::function<void()>& body) {
  try {
    body();
  } catch (const Interrupted&) {
    finish_run(run_id, "interrupted");
    throw;
  } catch (...) {
    finish_run(run_id, "failed");
    throw;
  }
  finish_run(run_id, "finished");
}

void Registry::guard_run(int64_t run_id, const std::function<void()>& body) {
  try {
    body();
  } catch (...) {
    finish_run(run_id, "failed");
    throw;
  }
}

void Registry::add_input(int64_t run_id, int64_t input_run_id, const std::string& path, const std::string& sha256) {
  Statement del(db_, "DELETE FROM run_inputs WHERE run_id=? AND path=?;", path_);
  del.bind(1, run_id).bind(2, path);
  del.step();
  Statement s(db_, "INSERT INTO run_inputs(run_id, input_run_id, path, sha256) VALUES(?,?,?,?);", path_);
  s.bind(1, run_id).bind(2, input_run_id).bind(3, path).bind(4, sha256);
  s.step();
}

RunRecord Registry::run(int64_t run_id) const {
  Statement s(db_, std::string("SELECT ") + kRunColumns + " FROM runs WHERE id=?;", path_);
  s.bind(1, run_id);
  if (!s.step()) throw RunError(path_ + ": no run with id " + std::to_string(run_id));
  return read_run(s);
}

std::vector<RunRecord> Registry::runs(const std::string& stage) const {
  std::string sql = std::string("SELECT ") + kRunColumns + " FROM runs";
  if (!stage.empty()) sql += " WHERE stage=?";
  Statement s(db_, sql + " ORDER BY id;", path_);
  if (!stage.empty()) s.bind(1, stage);
  std::vector<RunRecord> out;
  while (s.step()) out.push_back(read_run(s));
  return out;
}

std::vector<ArtifactRecord> Registry::artifacts(int64_t run_id) const {
  Statement s(db_, "SELECT kind, path, sha256, bytes FROM artifacts WHERE run_id=? ORDER BY rowid;", path_);
  s.bind(1, run_id);
  std::vector<ArtifactRecord> out;
  while (s.step()) out.push_back({s.text(0), s.text(1), s.text(2), s.integer(3)});
  return out;
}

int64_t Registry::run_of_artifact(const std::string& path) const {
  Statement s(db_, "SELECT run_id FROM artifacts WHERE path=? ORDER BY run_id DESC LIMIT 1;", path_);
  s.bind(1, path);
  return s.step() ? s.integer(0) : 0;
}

}  // namespace dcuprl

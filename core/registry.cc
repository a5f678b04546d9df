#include "core/registry.h"

#include <sqlite3.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/build_info.h"
#include "core/error.h"
#include "core/file_system_kind.h"
#include "core/registry_records.h"
#include "core/sha256.h"
#include "core/sqlite_statement.h"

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

RunRecord read_run(const SqliteStatement& s) {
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

using nlohmann::json;

}  // namespace

RegistryModeChoice choose_registry_mode(const std::string& path) {
  const char* forced = std::getenv("DCUPRL_REGISTRY_MODE");
  const std::string env = forced ? forced : "";
  if (env == "records") return {RegistryMode::records, "records mode (DCUPRL_REGISTRY_MODE=records)"};
  if (env == "direct") return {RegistryMode::direct, "direct, WAL mode (DCUPRL_REGISTRY_MODE=direct)"};
  if (!env.empty() && env != "auto") {
    throw InputError("DCUPRL_REGISTRY_MODE=" + env + ": not one of direct, records, auto");
  }
  const std::string dir = registry_records_dir(path);
  const FileSystemKind fs_kind = file_system_of(std::filesystem::absolute(path).parent_path().string());
  if (fs_kind.network) {
    return {RegistryMode::records, "records mode: on " + fs_kind.name +
                                       ", a network file system, where SQLite's WAL and locks do not hold; "
                                       "each process writes its own file in " + dir};
  }
  if (std::filesystem::is_directory(dir)) {
    return {RegistryMode::records, "records mode (" + dir + " exists: this registry is recorded that way)"};
  }
  return {RegistryMode::direct, "direct, WAL mode (on " + fs_kind.name + ", a local file system)"};
}

std::string sqlite_real_text(double value) {
  char text[64];
  sqlite3_snprintf(sizeof(text), text, "%!.15g", value);  // what SQLite's REAL-to-TEXT conversion writes
  return text;
}

Registry::Registry(const std::string& path) : path_(path) {
  const RegistryModeChoice choice = choose_registry_mode(path);
  mode_ = choice.mode;
  // To stderr, the log: a stage's stdout is its result (the workflow keeps depth_train eval's as eval.txt).
  std::fprintf(stderr, "run registry %s: %s\n", path.c_str(), choice.reason.c_str());
  make_parent_dirs(path);
  try {
    if (mode_ == RegistryMode::direct) {
      open_file();
      exec("PRAGMA journal_mode=WAL;");
    } else {
      open_view();
    }
    create_schema();
    if (mode_ == RegistryMode::records) {
      fold_record_files();
      records_ = std::make_unique<RecordWriter>(registry_records_dir(path));
    }
  } catch (const InputError&) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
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

void Registry::open_file() {
  if (sqlite3_open(path_.c_str(), &db_) != SQLITE_OK) {
    std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    throw InputError(path_ + ": cannot open run registry: " + msg);
  }
  sqlite3_busy_timeout(db_, 10000);
}

// The file is never opened as a database here: its bytes are read at once (it only changes by a rename,
// so one read is one version) and the view lives in memory.
void Registry::open_view() {
  if (sqlite3_open(":memory:", &db_) != SQLITE_OK) throw RunError(path_ + ": sqlite: cannot open a database in memory");
  const std::string wal = path_ + "-wal";
  std::error_code ec;
  if (std::filesystem::exists(wal, ec) && std::filesystem::file_size(wal, ec) > 0) {
    // A registry written in direct mode and moved here, its last writer killed: take the WAL in first.
    sqlite3* file = nullptr;
    const int rc = sqlite3_open(path_.c_str(), &file);
    char* err = nullptr;
    if (rc != SQLITE_OK || sqlite3_exec(file, "PRAGMA wal_checkpoint(TRUNCATE);", nullptr, nullptr, &err) != SQLITE_OK) {
      std::string msg = err ? err : sqlite3_errmsg(file);
      sqlite3_free(err);
      sqlite3_close(file);
      throw RunError("cannot take in " + wal + ": " + msg);
    }
    sqlite3_close(file);
  }
  std::ifstream in(path_, std::ios::binary);
  if (!in) return;  // no registry yet: the view starts empty
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.empty()) return;
  auto* copy = static_cast<unsigned char*>(sqlite3_malloc64(bytes.size()));
  if (!copy) throw RunError(path_ + ": out of memory reading the registry");
  std::memcpy(copy, bytes.data(), bytes.size());
  // A file last written in WAL mode says so in header bytes 18-19; in memory it is a rollback database.
  if (bytes.size() >= 20 && copy[18] == 2 && copy[19] == 2) copy[18] = copy[19] = 1;
  const auto n = static_cast<sqlite3_int64>(bytes.size());
  if (sqlite3_deserialize(db_, "main", copy, n, n, SQLITE_DESERIALIZE_FREEONCLOSE | SQLITE_DESERIALIZE_RESIZEABLE) !=
      SQLITE_OK) {
    throw RunError(std::string("sqlite: ") + sqlite3_errmsg(db_));
  }
}

void Registry::create_schema() {
  const int version = schema_version();
  if (version > kRegistrySchemaVersion) {
    throw InputError(path_ + ": run registry schema version " + std::to_string(version) +
                     " is newer than this build's " + std::to_string(kRegistrySchemaVersion));
  }
  if (version < kRegistrySchemaVersion) {
    // Version 0 is an empty file; later versions add their migrations here, one step at a time.
    exec(std::string("BEGIN;") + kSchemaV1 + "PRAGMA user_version=1; COMMIT;");
  }
  // Not a schema change: evaluate replaces episode rows by (run, episode), registries of v1 get it too.
  exec("CREATE INDEX IF NOT EXISTS episodes_run_episode ON episodes(run_id, episode);");
}

Registry::~Registry() {
  records_.reset();  // renames the record file before the view goes
  sqlite3_close(db_);
}

void Registry::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw RunError(path_ + ": sqlite: " + msg);
  }
}

std::vector<std::vector<std::string>> Registry::query(const std::string& sql) const {
  SqliteStatement s(db_, sql, path_);
  std::vector<std::vector<std::string>> rows;
  while (s.step()) {
    std::vector<std::string> row;
    for (int c = 0; c < s.columns(); ++c) row.push_back(s.text(c));
    rows.push_back(std::move(row));
  }
  return rows;
}

void Registry::add_episodes(int64_t run_id, const std::vector<EpisodeRow>& rows) {
  if (recording()) {
    json list = json::array();
    for (const EpisodeRow& r : rows) {
      list.push_back({r.episode, r.seed, r.success, r.crashed, r.steps, r.episode_return, r.path_length_m,
                      r.min_clearance_m});
    }
    record(run_id, {{"op", "episodes"}, {"rows", std::move(list)}});
  }
  const bool own_transaction = sqlite3_get_autocommit(db_) != 0;  // a fold holds one already
  if (own_transaction) exec("BEGIN IMMEDIATE;");
  try {
    SqliteStatement del(db_, "DELETE FROM episodes WHERE run_id = ? AND episode = ?;", path_);
    SqliteStatement ins(db_, "INSERT INTO episodes(run_id, episode, seed, success, crashed, steps, return, path_length_m, "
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
    if (own_transaction) exec("COMMIT;");
  } catch (...) {
    if (own_transaction) exec("ROLLBACK;");
    throw;
  }
}

std::vector<EpisodeRow> Registry::episodes(int64_t run_id) const {
  SqliteStatement s(db_, "SELECT episode, seed, success, crashed, steps, return, path_length_m, min_clearance_m FROM episodes "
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
  SqliteStatement s(db_, "SELECT step, value FROM metrics WHERE run_id = ? AND key = ? ORDER BY step, rowid;", path_);
  s.bind(1, run_id).bind(2, key);
  std::vector<MetricPoint> points;
  while (s.step()) points.push_back({s.integer(0), s.real(1)});
  return points;
}

std::vector<int64_t> Registry::inputs_within_stage(const std::string& stage) const {
  SqliteStatement s(db_, "SELECT DISTINCT i.input_run_id FROM run_inputs i JOIN runs m ON m.id = i.run_id "
                   "JOIN runs s ON s.id = i.input_run_id WHERE m.stage = ? AND s.stage = ? ORDER BY i.input_run_id;",
              path_);
  s.bind(1, stage).bind(2, stage);
  std::vector<int64_t> ids;
  while (s.step()) ids.push_back(s.integer(0));
  return ids;
}

void Registry::add_depth_metrics(int64_t run_id, const DepthMetricsRow& r) {
  if (recording()) {
    record(run_id, {{"op", "depth_metrics"}, {"data", r.data}, {"predictor", r.predictor}, {"split", r.split},
                    {"scaling", r.scaling}, {"abs_rel", r.abs_rel}, {"sq_rel", r.sq_rel}, {"rmse", r.rmse},
                    {"rmse_log", r.rmse_log}, {"a1", r.a1}, {"a2", r.a2}, {"a3", r.a3}});
  }
  SqliteStatement s(db_, "INSERT INTO depth_metrics(run_id, data, predictor, split, scaling, abs_rel, sq_rel, rmse, rmse_log, "
                   "a1, a2, a3) VALUES(?,?,?,?,?,?,?,?,?,?,?,?);", path_);
  s.bind(1, run_id).bind(2, r.data).bind(3, r.predictor).bind(4, r.split).bind(5, r.scaling).bind(6, r.abs_rel)
      .bind(7, r.sq_rel).bind(8, r.rmse).bind(9, r.rmse_log).bind(10, r.a1).bind(11, r.a2).bind(12, r.a3);
  s.step();
}

std::vector<DepthMetricsRow> Registry::depth_metrics(int64_t run_id) const {
  SqliteStatement s(db_, "SELECT data, predictor, split, scaling, abs_rel, sq_rel, rmse, rmse_log, a1, a2, a3 FROM depth_metrics "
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
  SqliteStatement s(db_, "PRAGMA user_version;", path_);
  return s.step() ? static_cast<int>(s.integer(0)) : 0;
}

int64_t Registry::start_run(const std::string& stage, const std::string& name, const std::string& config_json,
                            bool resume, const std::string& libtorch, const std::string& blas) {
  if (resume) {
    if (const int64_t id = newest_run(stage, name)) {
      reopen_run(id, git_revision(), host_name());
      return id;
    }
  }
  RunRecord r;
  r.stage = stage;
  r.name = name;
  r.config_json = config_json;
  r.git_rev = git_revision();
  r.host = host_name();
  r.started_at = utc_timestamp();
  return insert_run(r, libtorch, blas);
}

int64_t Registry::newest_run(const std::string& stage, const std::string& name) const {
  SqliteStatement find(db_, "SELECT id FROM runs WHERE stage=? AND name=? ORDER BY id DESC LIMIT 1;", path_);
  find.bind(1, stage).bind(2, name);
  return find.step() ? find.integer(0) : 0;
}

int64_t Registry::insert_run(const RunRecord& r, const std::string& libtorch, const std::string& blas) {
  SqliteStatement ins(db_,
                "INSERT INTO runs(stage, name, config_json, git_rev, host, libtorch, blas, started_at, status) "
                "VALUES(?,?,?,?,?,?,?,?,'running');",
                path_);
  ins.bind(1, r.stage).bind(2, r.name).bind(3, r.config_json).bind(4, r.git_rev).bind(5, r.host);
  ins.bind(6, libtorch).bind(7, blas).bind(8, r.started_at);
  ins.step();
  const int64_t id = sqlite3_last_insert_rowid(db_);
  if (recording()) {
    const int64_t handle = static_cast<int64_t>(handle_of_run_.size()) + 1;
    handle_of_run_[id] = handle;
    records_->append({{"op", "start"}, {"r", handle}, {"stage", r.stage}, {"name", r.name}, {"config_json", r.config_json},
                      {"git_rev", r.git_rev}, {"host", r.host}, {"libtorch", libtorch}, {"blas", blas},
                      {"started_at", r.started_at}});
  }
  return id;
}

void Registry::reopen_run(int64_t run_id, const std::string& git_rev, const std::string& host) {
  SqliteStatement upd(db_, "UPDATE runs SET status='running', finished_at=NULL, git_rev=?, host=? WHERE id=?;", path_);
  upd.bind(1, git_rev).bind(2, host).bind(3, run_id);
  upd.step();
  if (recording()) record(run_id, {{"op", "reopen"}, {"git_rev", git_rev}, {"host", host}});
}

int64_t Registry::add_completed_run(const RunRecord& r) {
  const int64_t id = insert_run(r, "", "");
  finish_run_at(id, r.status, r.finished_at);
  return id;
}

void Registry::finish_run(int64_t run_id, const std::string& status) { finish_run_at(run_id, status, utc_timestamp()); }

void Registry::finish_run_at(int64_t run_id, const std::string& status, const std::string& at) {
  SqliteStatement s(db_, "UPDATE runs SET status=?, finished_at=? WHERE id=?;", path_);
  s.bind(1, status).bind(2, at).bind(3, run_id);
  s.step();
  if (recording()) {
    record(run_id, {{"op", "finish"}, {"status", status}, {"at", at}});
    records_->sync();  // a run's end survives a power cut
  }
}

void Registry::record(int64_t run_id, json op) {
  auto it = handle_of_run_.find(run_id);
  if (it == handle_of_run_.end()) {
    // A run this process did not start (a resumed or settled one, always the newest of its stage and
    // name): the fold finds it the same way.
    const RunRecord r = run(run_id);
    const int64_t handle = static_cast<int64_t>(handle_of_run_.size()) + 1;
    it = handle_of_run_.emplace(run_id, handle).first;
    records_->append({{"op", "attach"}, {"r", handle}, {"stage", r.stage}, {"name", r.name}});
  }
  op["r"] = it->second;
  records_->append(op);
}

int64_t Registry::settle_completed_run(const std::string& stage, const std::string& name, const std::string& kind,
                                       const std::string& output_path,
                                       const std::function<void(int64_t run_id)>& record_rest) {
  SqliteStatement find(db_, "SELECT id, status FROM runs WHERE stage=? AND name=? ORDER BY id DESC LIMIT 1;", path_);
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
  if (recording()) record(run_id, {{"op", "metric"}, {"step", step}, {"key", key}, {"value", value}});
  insert_metric(run_id, step, key, value);
}

void Registry::insert_metric(int64_t run_id, int64_t step, const std::string& key, double value) {
  SqliteStatement s(db_, "INSERT INTO metrics(run_id, step, key, value) VALUES(?,?,?,?);", path_);
  s.bind(1, run_id).bind(2, step).bind(3, key).bind(4, value);
  s.step();
}

void Registry::remove_metrics_after(int64_t run_id, int64_t step) {
  if (recording()) record(run_id, {{"op", "remove_metrics_after"}, {"step", step}});
  SqliteStatement s(db_, "DELETE FROM metrics WHERE run_id=? AND step>?;", path_);
  s.bind(1, run_id).bind(2, step);
  s.step();
}

void Registry::set_metric(int64_t run_id, int64_t step, const std::string& key, double value) {
  if (recording()) record(run_id, {{"op", "set_metric"}, {"step", step}, {"key", key}, {"value", value}});
  SqliteStatement del(db_, "DELETE FROM metrics WHERE run_id=? AND step=? AND key=?;", path_);
  del.bind(1, run_id).bind(2, step).bind(3, key);
  del.step();
  insert_metric(run_id, step, key, value);
}

void Registry::add_artifact(int64_t run_id, const ArtifactRecord& a) {
  if (recording()) {
    record(run_id, {{"op", "artifact"}, {"kind", a.kind}, {"path", a.path}, {"sha256", a.sha256}, {"bytes", a.bytes}});
  }
  SqliteStatement s(db_, "INSERT OR REPLACE INTO artifacts(run_id, kind, path, sha256, bytes) VALUES(?,?,?,?,?);", path_);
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
  // The input's run is this view's id: the fold finds it again by the artifact's path.
  if (recording()) record(run_id, {{"op", "input"}, {"path", path}, {"sha256", sha256}});
  SqliteStatement del(db_, "DELETE FROM run_inputs WHERE run_id=? AND path=?;", path_);
  del.bind(1, run_id).bind(2, path);
  del.step();
  SqliteStatement s(db_, "INSERT INTO run_inputs(run_id, input_run_id, path, sha256) VALUES(?,?,?,?);", path_);
  s.bind(1, run_id).bind(2, input_run_id).bind(3, path).bind(4, sha256);
  s.step();
}

RunRecord Registry::run(int64_t run_id) const {
  SqliteStatement s(db_, std::string("SELECT ") + kRunColumns + " FROM runs WHERE id=?;", path_);
  s.bind(1, run_id);
  if (!s.step()) throw RunError(path_ + ": no run with id " + std::to_string(run_id));
  return read_run(s);
}

std::vector<RunRecord> Registry::runs(const std::string& stage) const {
  std::string sql = std::string("SELECT ") + kRunColumns + " FROM runs";
  if (!stage.empty()) sql += " WHERE stage=?";
  SqliteStatement s(db_, sql + " ORDER BY id;", path_);
  if (!stage.empty()) s.bind(1, stage);
  std::vector<RunRecord> out;
  while (s.step()) out.push_back(read_run(s));
  return out;
}

std::vector<ArtifactRecord> Registry::artifacts(int64_t run_id) const {
  SqliteStatement s(db_, "SELECT kind, path, sha256, bytes FROM artifacts WHERE run_id=? ORDER BY rowid;", path_);
  s.bind(1, run_id);
  std::vector<ArtifactRecord> out;
  while (s.step()) out.push_back({s.text(0), s.text(1), s.text(2), s.integer(3)});
  return out;
}

int64_t Registry::run_of_artifact(const std::string& path) const {
  SqliteStatement s(db_, "SELECT run_id FROM artifacts WHERE path=? ORDER BY run_id DESC LIMIT 1;", path_);
  s.bind(1, path);
  return s.step() ? s.integer(0) : 0;
}

}  // namespace dcuprl

// Registry, records mode: folding the record files' lines into a database (the view, at open), and
// writing the view as the registry file (`registry fold`).
#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/build_info.h"
#include "core/error.h"
#include "core/registry.h"
#include "core/registry_records.h"
#include "core/sqlite_statement.h"

namespace dcuprl {
namespace {

using nlohmann::json;

// Which lines of which record file the database holds, and what run each file's handles name.
const char* kFoldTables = R"sql(
CREATE TABLE IF NOT EXISTS record_folds(records TEXT PRIMARY KEY, lines INTEGER NOT NULL, complete INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS record_handles(records TEXT NOT NULL, handle INTEGER NOT NULL, run_id INTEGER NOT NULL,
  PRIMARY KEY(records, handle));
)sql";

double real(const json& v) { return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>(); }

std::string text(const json& op, const char* field) { return op.at(field).get<std::string>(); }

void write_bytes_durably(const std::string& path, const unsigned char* bytes, int64_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw RunError(path + ": cannot write: " + std::strerror(errno));
  const bool written = std::fwrite(bytes, 1, static_cast<size_t>(size), f) == static_cast<size_t>(size) &&
                       std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
  const int error = errno;
  std::fclose(f);
  if (!written) {
    std::remove(path.c_str());
    throw RunError(path + ": cannot write: " + std::strerror(error));
  }
}

}  // namespace

void Registry::fold_record_files() {
  exec(kFoldTables);
  struct Folded {
    int64_t lines = 0;
    bool complete = false;
  };
  std::map<std::string, Folded> folded;
  {
    SqliteStatement s(db_, "SELECT records, lines, complete FROM record_folds;", path_);
    while (s.step()) folded[s.text(0)] = {s.integer(1), s.integer(2) != 0};
  }
  for (const RecordFile& f : list_record_files(registry_records_dir(path_))) {
    const Folded before = folded.count(f.key) ? folded[f.key] : Folded{};
    if (before.complete) continue;
    const std::vector<json> lines = read_record_lines(f.path);
    const auto n = static_cast<int64_t>(lines.size());
    if (n < before.lines) throw RunError(f.path + ": " + std::to_string(n) + " lines where " +
                                         std::to_string(before.lines) + " were folded before (the file was cut)");
    if (n == before.lines && !f.complete) continue;
    fold_record_file(f.key, lines, before.lines, f.complete);
    unfolded_lines_ += n - before.lines;
    ++record_files_folded_;
  }
}

void Registry::fold_record_file(const std::string& key, const std::vector<json>& lines, int64_t done, bool complete) {
  std::map<int64_t, int64_t> run_of_handle;
  {
    SqliteStatement s(db_, "SELECT handle, run_id FROM record_handles WHERE records=?;", path_);
    s.bind(1, key);
    while (s.step()) run_of_handle[s.integer(0)] = s.integer(1);
  }
  SqliteStatement keep_handle(db_, "INSERT OR REPLACE INTO record_handles(records, handle, run_id) VALUES(?,?,?);", path_);
  const auto set_handle = [&](int64_t handle, int64_t run_id) {
    run_of_handle[handle] = run_id;
    keep_handle.reset();
    keep_handle.bind(1, key).bind(2, handle).bind(3, run_id);
    keep_handle.step();
  };
  exec("BEGIN;");
  size_t line = static_cast<size_t>(done);
  try {
    for (; line < lines.size(); ++line) {
      const json& op = lines[line];
      const std::string what = op.at("op").get<std::string>();
      if (what == "records") {
        if (op.value("version", 0) > kRegistryRecordsVersion) {
          throw RunError("records of version " + std::to_string(op.value("version", 0)) + ", newer than this build's " +
                         std::to_string(kRegistryRecordsVersion));
        }
        continue;
      }
      const int64_t handle = op.at("r").get<int64_t>();
      if (what == "start") {
        RunRecord r;
        r.stage = text(op, "stage");
        r.name = text(op, "name");
        r.config_json = text(op, "config_json");
        r.git_rev = text(op, "git_rev");
        r.host = text(op, "host");
        r.started_at = text(op, "started_at");
        set_handle(handle, insert_run(r, text(op, "libtorch"), text(op, "blas")));
        continue;
      }
      if (what == "attach") {
        const int64_t id = newest_run(text(op, "stage"), text(op, "name"));
        if (id == 0) throw RunError("no run of stage " + text(op, "stage") + " and name " + text(op, "name") + " to continue");
        set_handle(handle, id);
        continue;
      }
      const auto it = run_of_handle.find(handle);
      if (it == run_of_handle.end()) throw RunError("run handle " + std::to_string(handle) + " was never started");
      const int64_t id = it->second;
      if (what == "reopen") {
        reopen_run(id, text(op, "git_rev"), text(op, "host"));
      } else if (what == "finish") {
        finish_run_at(id, text(op, "status"), text(op, "at"));
      } else if (what == "metric") {
        insert_metric(id, op.at("step").get<int64_t>(), text(op, "key"), real(op.at("value")));
      } else if (what == "set_metric") {
        set_metric(id, op.at("step").get<int64_t>(), text(op, "key"), real(op.at("value")));
      } else if (what == "remove_metrics_after") {
        remove_metrics_after(id, op.at("step").get<int64_t>());
      } else if (what == "artifact") {
        add_artifact(id, {text(op, "kind"), text(op, "path"), text(op, "sha256"), op.at("bytes").get<int64_t>()});
      } else if (what == "input") {
        const std::string path = text(op, "path");
        add_input(id, run_of_artifact(path), path, text(op, "sha256"));
      } else if (what == "episodes") {
        std::vector<EpisodeRow> rows;
        for (const json& r : op.at("rows")) {
          EpisodeRow e;
          e.episode = r.at(0).get<int64_t>();
          e.seed = r.at(1).get<int64_t>();
          e.success = r.at(2).get<bool>();
          e.crashed = r.at(3).get<bool>();
          e.steps = r.at(4).get<int64_t>();
          e.episode_return = real(r.at(5));
          e.path_length_m = real(r.at(6));
          e.min_clearance_m = real(r.at(7));
          rows.push_back(e);
        }
        add_episodes(id, rows);
      } else if (what == "depth_metrics") {
        add_depth_metrics(id, {text(op, "data"), text(op, "predictor"), text(op, "split"), text(op, "scaling"),
                               real(op.at("abs_rel")), real(op.at("sq_rel")), real(op.at("rmse")),
                               real(op.at("rmse_log")), real(op.at("a1")), real(op.at("a2")), real(op.at("a3"))});
      } else {
        throw RunError("unknown record \"" + what + "\"");
      }
    }
    SqliteStatement mark(db_, "INSERT OR REPLACE INTO record_folds(records, lines, complete) VALUES(?,?,?);", path_);
    mark.bind(1, key).bind(2, static_cast<int64_t>(lines.size())).bind(3, static_cast<int64_t>(complete));
    mark.step();
    exec("COMMIT;");
  } catch (const std::exception& e) {
    exec("ROLLBACK;");
    throw RunError(registry_records_dir(path_) + "/" + key + ".jsonl: line " + std::to_string(line + 1) + ": " + e.what());
  }
}

FoldSummary Registry::fold_into_file() {
  FoldSummary summary;
  summary.runs = static_cast<int64_t>(runs().size());
  if (mode_ != RegistryMode::records) return summary;
  summary.record_files = record_files_folded_;
  summary.lines_folded = unfolded_lines_;
  const int64_t own_lines = records_ ? records_->lines() : 0;
  if (unfolded_lines_ == 0 && own_lines == own_lines_in_file_ && std::filesystem::exists(path_)) {
    return summary;  // the file holds everything already
  }
  if (own_lines > 0) {
    // This process's own lines are in the view already: the file says so, and names their runs.
    exec("BEGIN;");
    SqliteStatement mark(db_, "INSERT OR REPLACE INTO record_folds(records, lines, complete) VALUES(?,?,0);", path_);
    mark.bind(1, records_->key()).bind(2, records_->lines());
    mark.step();
    SqliteStatement keep(db_, "INSERT OR REPLACE INTO record_handles(records, handle, run_id) VALUES(?,?,?);", path_);
    for (const auto& [run_id, handle] : handle_of_run_) {
      keep.reset();
      keep.bind(1, records_->key()).bind(2, handle).bind(3, run_id);
      keep.step();
    }
    exec("COMMIT;");
  }
  sqlite3_int64 size = 0;
  unsigned char* bytes = sqlite3_serialize(db_, "main", &size, 0);
  if (!bytes) throw RunError(path_ + ": sqlite: cannot serialize the registry");
  // A name of this process's own: two folds at once each rename a complete file, and the record files
  // stay, so what the later rename lacks is folded again at the next open.
  const std::string partial = path_ + "." + host_name() + "." + std::to_string(::getpid()) + ".partial";
  try {
    write_bytes_durably(partial, bytes, size);
  } catch (...) {
    sqlite3_free(bytes);
    throw;
  }
  sqlite3_free(bytes);
  std::error_code ec;
  std::filesystem::rename(partial, path_, ec);
  if (ec) {
    std::filesystem::remove(partial);
    throw RunError(path_ + ": cannot replace the registry: " + ec.message());
  }
  unfolded_lines_ = 0;
  record_files_folded_ = 0;
  own_lines_in_file_ = own_lines;
  return summary;
}

}  // namespace dcuprl

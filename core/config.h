// A YAML configuration read with validation: every key a program reads is recorded, defaults included,
// so that `check_all_keys_known()` can reject unknown or misspelt keys by their full path, and
// `resolved_yaml()` prints the configuration actually in force (`--print-config`).
//
// Paths are dotted with list indices: "collect.length", "meshes[2].file". A value of the wrong type is an
// InputError naming the file, the key path and the line.
#pragma once
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace dcuprl {

class Config {
 public:
  Config();  // empty configuration: every key takes its default
  ~Config();
  Config(const Config&);
  Config& operator=(const Config&);

  static Config load_file(const std::string& path);
  static Config from_text(const std::string& yaml_text, const std::string& origin);

  const std::string& origin() const { return origin_; }
  // Where the value at path came from: "--set" when the command line set it (or a section above it), else
  // origin(). Errors about a value name this, so a bad --set is not blamed on the file.
  std::string origin_of(const std::string& path) const;
  bool has(const std::string& path) const;
  size_t list_size(const std::string& path) const;  // 0 when absent

  template <class T>
  T get(const std::string& path, const T& fallback) const;
  template <class T>
  T require(const std::string& path) const;
  // get() within a stated range [lo, hi] ((lo, hi] with lo_open): outside it, require_in_range's error.
  template <class T>
  T get_in_range(const std::string& path, const T& fallback, double lo, double hi, bool lo_open = false) const;

  // Replaces or adds a value from the command line ("collect.length=200"), parsed as YAML.
  void set_override(const std::string& assignment);

  // Marks a subtree as owned by another program (e.g. rl_train's section read by collect), so its keys
  // are not reported as unknown here.
  void allow_subtree(const std::string& path);

  // Throws InputError naming the first key present in the file that no one read.
  void check_all_keys_known() const;

  std::string resolved_yaml() const;
  // The whole configuration, or one section of it ("collect"): what a stage's outputs record as their identity.
  std::string resolved_json(const std::string& subtree = "") const;
  // The whole configuration less one top-level section.
  std::string resolved_json_without(const std::string& section) const;

 private:
  struct Nodes;
  std::unique_ptr<Nodes> nodes_;
  std::string origin_;
  std::set<std::string> overridden_paths_;
  mutable std::set<std::string> read_paths_;
  std::set<std::string> allowed_subtrees_;
};

// The error of a number outside its stated range, naming the file (origin), the key, the range and the
// value: "<origin>: <key>: must be in [lo, hi], found v" ("(lo, hi]" with lo_open).
void require_in_range(const std::string& origin, const std::string& key, double value, double lo, double hi,
                      bool lo_open = false);

}  // namespace dcuprl

#include "core/config.h"

#include <map>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace dcuprl {

struct Config::Nodes {
  YAML::Node root{YAML::NodeType::Map};
  YAML::Node resolved{YAML::NodeType::Map};
  // Command-line values a later --set (or a flag, which the stages turn into one) replaced: still checked
  // when the key is read, so a bad value never passes for being overridden.
  std::map<std::string, std::vector<YAML::Node>> replaced;
};

namespace {

struct PathPart {
  std::string key;  // empty for a list index
  size_t index = 0;
};

std::vector<PathPart> split_path(const std::string& path) {
  std::vector<PathPart> parts;
  size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '.') {
      ++i;
      continue;
    }
    if (path[i] == '[') {
      size_t close = path.find(']', i);
      const std::string index = close == std::string::npos ? "" : path.substr(i + 1, close - i - 1);
      if (index.empty() || index.size() > 9 || index.find_first_not_of("0123456789") != std::string::npos) {
        throw InputError("key '" + path + "': a list index is written [N] with N a non-negative integer");
      }
      parts.push_back({"", std::stoul(index)});
      i = close + 1;
      continue;
    }
    size_t end = path.find_first_of(".[", i);
    if (end == std::string::npos) end = path.size();
    parts.push_back({path.substr(i, end - i), 0});
    i = end;
  }
  return parts;
}

// `reward: 5` where `reward.kind` is looked up is the file's error, named here (yaml-cpp would say
// "operator[] call on a scalar").
[[noreturn]] void throw_not_a_mapping(const std::string& origin, const std::string& path, const PathPart& part,
                                      const YAML::Node& node) {
  const std::string parent = path.substr(0, path.rfind("." + part.key) == std::string::npos ? 0 : path.rfind("." + part.key));
  throw InputError(origin + ": " + (parent.empty() ? std::string("the top level") : parent) +
                   ": expected a mapping of keys (for '" + part.key + "'), found " +
                   (node.IsSequence() ? "a list" : "'" + (node.IsScalar() ? node.Scalar() : std::string()) + "'") +
                   (node.Mark().line >= 0 ? " (line " + std::to_string(node.Mark().line + 1) + ")" : ""));
}

YAML::Node find_node(const YAML::Node& root, const std::string& path, const std::string& origin) {
  YAML::Node node;
  node.reset(root);
  for (const PathPart& part : split_path(path)) {
    if (part.key.empty()) {
      if (!node.IsSequence() || part.index >= node.size()) return YAML::Node(YAML::NodeType::Undefined);
      YAML::Node next = node[part.index];
      node.reset(next);
    } else {
      if (node.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
      if (!node.IsMap()) throw_not_a_mapping(origin, path, part, node);
      const YAML::Node& const_node = node;
      YAML::Node next = const_node[part.key];
      if (!next.IsDefined()) return next;
      node.reset(next);
    }
  }
  return node;
}

// Walks to `path`, creating maps on the way; list elements must exist already.
YAML::Node make_node(YAML::Node root, const std::string& path, const std::string& origin) {
  YAML::Node node;
  node.reset(root);
  for (const PathPart& part : split_path(path)) {
    YAML::Node next;
    if (part.key.empty()) {
      if (node.IsDefined() && !node.IsNull() && !node.IsSequence()) {
        throw InputError(origin + ": " + path + ": expected a list before [" + std::to_string(part.index) + "]");
      }
      next.reset(node[part.index]);
    } else {
      if (node.IsDefined() && !node.IsNull() && !node.IsMap()) throw_not_a_mapping(origin, path, part, node);
      next.reset(node[part.key]);
    }
    node.reset(next);
  }
  return node;
}

template <class T>
const char* type_name() {
  if constexpr (std::is_same_v<T, bool>) return "true or false";
  if constexpr (std::is_unsigned_v<T>) return "a non-negative integer";
  if constexpr (std::is_integral_v<T>) return "an integer";
  if constexpr (std::is_floating_point_v<T>) return "a finite number";
  if constexpr (std::is_same_v<T, std::string>) return "a string";
  return "a list of finite numbers";
}

// Well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF): names go into JSON,
// the registry and the report, which take nothing else.
bool valid_utf8(const std::string& s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    int extra = 0;
    uint32_t cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      extra = 1, cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      extra = 2, cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      extra = 3, cp = c & 0x07;
    } else {
      return false;
    }
    if (i + static_cast<size_t>(extra) >= s.size()) return false;  // cut short
    for (int k = 1; k <= extra; ++k) {
      const auto d = static_cast<unsigned char>(s[i + static_cast<size_t>(k)]);
      if ((d & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    const uint32_t least[] = {0, 0x80, 0x800, 0x10000};
    if (cp < least[extra] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += static_cast<size_t>(extra) + 1;
  }
  return true;
}

template <class T>
T convert(const YAML::Node& node, const std::string& origin, const std::string& path) {
  if constexpr (std::is_same_v<T, std::string>) {
    if (node.IsScalar() && !valid_utf8(node.Scalar())) {
      std::ostringstream msg;
      msg << origin << ": " << path;
      if (node.Mark().line >= 0) msg << " (line " << node.Mark().line + 1 << ")";
      msg << ": not UTF-8 text";
      throw InputError(msg.str());
    }
  }
  try {
    if constexpr (std::is_same_v<T, std::string>) {
      if (!node.IsScalar()) throw YAML::BadConversion(node.Mark());
    }
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      // yaml-cpp accepts "2.5" for an int on some versions; be strict.
      const std::string text = node.Scalar();
      if (text.find_first_of(".eE") != std::string::npos) throw YAML::BadConversion(node.Mark());
    }
    if constexpr (std::is_unsigned_v<T> && !std::is_same_v<T, bool>) {
      // yaml-cpp wraps "-5" around to 2^64 - 5.
      if (node.Scalar().find('-') != std::string::npos) throw YAML::BadConversion(node.Mark());
    }
    T value = node.as<T>();
    // YAML has .nan and .inf; no setting of this project means either.
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(value)) throw YAML::BadConversion(node.Mark());
    }
    if constexpr (std::is_same_v<T, std::vector<double>>) {
      for (double v : value) {
        if (!std::isfinite(v)) throw YAML::BadConversion(node.Mark());
      }
    }
    return value;
  } catch (const YAML::Exception&) {
    std::ostringstream msg;
    msg << origin << ": " << path;
    if (node.Mark().line >= 0) msg << " (line " << node.Mark().line + 1 << ")";
    msg << ": expected " << type_name<T>();
    if (node.IsScalar()) msg << ", found '" << node.Scalar() << "'";
    throw InputError(msg.str());
  }
}

}  // namespace

Config::Config() : nodes_(std::make_unique<Nodes>()), origin_("<defaults>") {}
Config::~Config() = default;
Config::Config(const Config& other)
    : nodes_(std::make_unique<Nodes>()),
      origin_(other.origin_),
      overridden_paths_(other.overridden_paths_),
      read_paths_(other.read_paths_),
      allowed_subtrees_(other.allowed_subtrees_) {
  nodes_->root = YAML::Clone(other.nodes_->root);
  nodes_->resolved = YAML::Clone(other.nodes_->resolved);
  nodes_->replaced = other.nodes_->replaced;  // never changed in place: sharing the nodes is safe
}
Config& Config::operator=(const Config& other) {
  if (this != &other) {
    Config copy(other);
    std::swap(nodes_, copy.nodes_);
    origin_ = other.origin_;
    overridden_paths_ = other.overridden_paths_;
    read_paths_ = other.read_paths_;
    allowed_subtrees_ = other.allowed_subtrees_;
  }
  return *this;
}

Config Config::load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open config file");
  std::stringstream text;
  text << in.rdbuf();
  return from_text(text.str(), path);
}

Config Config::from_text(const std::string& yaml_text, const std::string& origin) {
  Config config;
  config.origin_ = origin;
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(origin + ": not valid YAML (line " + std::to_string(e.mark.line + 1) + "): " + e.msg);
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw InputError(origin + ": the top level must be a mapping of keys");
  config.nodes_->root = root;
  config.nodes_->resolved = YAML::Clone(root);
  return config;
}

bool Config::has(const std::string& path) const {
  YAML::Node node = find_node(nodes_->root, path, origin_);
  return node.IsDefined() && !node.IsNull();
}

size_t Config::list_size(const std::string& path) const {
  YAML::Node node = find_node(nodes_->root, path, origin_);
  if (!node.IsDefined() || node.IsNull()) return 0;
  if (!node.IsSequence()) throw InputError(origin_ + ": " + path + ": expected a list");
  read_paths_.insert(path);
  return node.size();
}

template <class T>
T Config::get(const std::string& path, const T& fallback) const {
  read_paths_.insert(path);
  const auto replaced = nodes_->replaced.find(path);
  if (replaced != nodes_->replaced.end()) {
    for (const YAML::Node& n : replaced->second) convert<T>(n, "--set", path);
  }
  YAML::Node node = find_node(nodes_->root, path, origin_);
  if (!node.IsDefined() || node.IsNull()) {
    make_node(nodes_->resolved, path, origin_) = fallback;
    return fallback;
  }
  return convert<T>(node, origin_of(path), path);
}

template <class T>
T Config::require(const std::string& path) const {
  read_paths_.insert(path);
  YAML::Node node = find_node(nodes_->root, path, origin_);
  if (!node.IsDefined() || node.IsNull()) throw InputError(origin_ + ": " + path + ": required key is missing");
  return convert<T>(node, origin_of(path), path);
}

void require_in_range(const std::string& origin, const std::string& key, double value, double lo, double hi,
                      bool lo_open) {
  if (value > hi || value < lo || (lo_open && value == lo)) {
    char text[160];
    std::snprintf(text, sizeof text, ": must be in %s%g, %g], found %g", lo_open ? "(" : "[", lo, hi, value);
    throw InputError(origin + ": " + key + text);
  }
}

template <class T>
T Config::get_in_range(const std::string& path, const T& fallback, double lo, double hi, bool lo_open) const {
  const T value = get<T>(path, fallback);
  require_in_range(origin_of(path), path, static_cast<double>(value), lo, hi, lo_open);
  const auto replaced = nodes_->replaced.find(path);
  if (replaced != nodes_->replaced.end()) {
    for (const YAML::Node& n : replaced->second) {
      require_in_range("--set", path, static_cast<double>(convert<T>(n, "--set", path)), lo, hi, lo_open);
    }
  }
  return value;
}
template double Config::get_in_range<double>(const std::string&, const double&, double, double, bool) const;
template int Config::get_in_range<int>(const std::string&, const int&, double, double, bool) const;
template int64_t Config::get_in_range<int64_t>(const std::string&, const int64_t&, double, double, bool) const;

#define DCUPRL_CONFIG_TYPE(T)                                             \
  template T Config::get<T>(const std::string&, const T&) const; \
  template T Config::require<T>(const std::string&) const;
DCUPRL_CONFIG_TYPE(bool)
DCUPRL_CONFIG_TYPE(int)
DCUPRL_CONFIG_TYPE(int64_t)
DCUPRL_CONFIG_TYPE(uint64_t)
DCUPRL_CONFIG_TYPE(double)
DCUPRL_CONFIG_TYPE(std::string)
DCUPRL_CONFIG_TYPE(std::vector<double>)
DCUPRL_CONFIG_TYPE(std::vector<int>)
DCUPRL_CONFIG_TYPE(std::vector<std::string>)
#undef DCUPRL_CONFIG_TYPE

std::string Config::origin_of(const std::string& path) const {
  for (const std::string& set : overridden_paths_) {
    if (path == set || path.rfind(set + ".", 0) == 0 || path.rfind(set + "[", 0) == 0) return "--set";
  }
  return origin_;
}

void Config::set_override(const std::string& assignment) {
  size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError("--set " + assignment + ": expected KEY=VALUE");
  const std::string path = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw InputError("--set " + assignment + ": value is not valid YAML: " + e.msg);
  }
  if (overridden_paths_.count(path)) {
    const YAML::Node before = find_node(nodes_->root, path, origin_);
    if (before.IsDefined() && !before.IsNull()) nodes_->replaced[path].push_back(YAML::Clone(before));
  }
  make_node(nodes_->root, path, "--set " + assignment) = value;
  make_node(nodes_->resolved, path, "--set " + assignment) = YAML::Clone(value);
  overridden_paths_.insert(path);
}

void Config::allow_subtree(const std::string& path) { allowed_subtrees_.insert(path); }

void Config::check_all_keys_known() const {
  std::vector<std::string> unknown;
  auto allowed = [&](const std::string& path) {
    if (read_paths_.count(path)) return true;
    for (const std::string& prefix : allowed_subtrees_) {
      if (path == prefix || path.rfind(prefix + ".", 0) == 0 || path.rfind(prefix + "[", 0) == 0) return true;
    }
    return false;
  };
  std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& node,
                                                                       const std::string& path) {
    if (node.IsMap()) {
      for (const auto& entry : node) {
        if (!entry.first.IsScalar()) {  // YAML allows a list or a mapping as a key (`? [a, b]: 1`); we do not
          throw InputError(origin_ + ": " + (path.empty() ? std::string("the top level") : "'" + path + "'") +
                           " has a key that is not a plain name (line " + std::to_string(entry.first.Mark().line + 1) + ")");
        }
        const std::string key = entry.first.Scalar();
        walk(entry.second, path.empty() ? key : path + "." + key);
      }
      return;
    }
    if (node.IsSequence()) {
      bool all_scalars = true;
      for (const auto& item : node) all_scalars = all_scalars && (item.IsScalar() || item.IsNull());
      if (!all_scalars) {
        for (size_t i = 0; i < node.size(); ++i) walk(node[i], path + "[" + std::to_string(i) + "]");
        return;
      }
    }
    if (!allowed(path)) {
      const std::string from = origin_of(path);
      std::string msg = from + ": unknown key '" + path + "'";
      if (from == origin_ && node.Mark().line >= 0) msg += " (line " + std::to_string(node.Mark().line + 1) + ")";
      unknown.push_back(msg);
    }
  };
  walk(nodes_->root, "");
  if (!unknown.empty()) {
    std::string msg = unknown.front();
    if (unknown.size() > 1) msg += " (and " + std::to_string(unknown.size() - 1) + " more)";
    throw InputError(msg);
  }
}

std::string Config::resolved_yaml() const {
  YAML::Emitter out;
  out << nodes_->resolved;
  return std::string(out.c_str()) + "\n";
}

namespace {
nlohmann::json to_json(const YAML::Node& node) {
  if (node.IsMap()) {
    nlohmann::json obj = nlohmann::json::object();
    for (const auto& entry : node) obj[entry.first.as<std::string>()] = to_json(entry.second);
    return obj;
  }
  if (node.IsSequence()) {
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& item : node) arr.push_back(to_json(item));
    return arr;
  }
  if (!node.IsScalar()) return nullptr;
  const std::string& s = node.Scalar();
  if (node.Tag() == "!") return s;  // quoted in the file
  bool b;
  if (YAML::convert<bool>::decode(node, b) && (s == "true" || s == "false")) return b;
  try {
    size_t used = 0;
    long long i = std::stoll(s, &used);
    if (used == s.size()) return i;
    double d = std::stod(s, &used);
    if (used == s.size()) return d;
  } catch (...) {
  }
  return s;
}
}  // namespace

std::string Config::resolved_json_without(const std::string& section) const {
  nlohmann::json j = to_json(nodes_->resolved);
  j.erase(section);
  return j.dump();
}

std::string Config::resolved_json(const std::string& subtree) const {
  if (subtree.empty()) return to_json(nodes_->resolved).dump();
  const YAML::Node node = find_node(nodes_->resolved, subtree, origin_);
  return node.IsDefined() ? to_json(node).dump() : std::string("{}");
}

}  // namespace dcuprl

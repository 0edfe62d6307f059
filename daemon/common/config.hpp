// Typed access to YAML configuration with errors that name the file, the key and the reason.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

namespace juggler {

//! A configuration error: "<file>: <key>: <reason>".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! A YAML node with the file and dotted key path it came from, for error messages.
class ConfigNode {
 public:
  ConfigNode(const YAML::Node& node, std::string file, std::string path);
  //! Throws ConfigError when the file is missing, not YAML, empty or not a map of keys.
  static ConfigNode load_file(const std::string& file);
  static ConfigNode parse(const std::string& text, const std::string& name);  //!< from a string

  bool has(const std::string& key) const;
  ConfigNode operator[](const std::string& key) const;  //!< required child; throws if missing
  ConfigNode at(std::size_t i) const;                   //!< required sequence element
  std::size_t size() const;                             //!< sequence length (0 if not a sequence)
  bool is_sequence() const { return node_.IsSequence(); }
  bool is_map() const { return node_.IsMap(); }

  double as_double() const;
  int as_int() const;
  bool as_bool() const;
  std::string as_string() const;
  std::vector<double> as_doubles(std::size_t expected = 0) const;  //!< expected 0: any length
  Eigen::Vector3d as_vec3() const;

  //! This node (and every child taken from it) with optional keys made required: get(key, def) then fails on
  //! a missing key instead of using `def`. For files that must be complete (a truncated one fails at start).
  ConfigNode complete() const;

  //! Optional scalar children with defaults (required under complete()); wrong types still throw.
  double get(const std::string& key, double def) const;
  int get(const std::string& key, int def) const;
  bool get(const std::string& key, bool def) const;
  std::string get(const std::string& key, const std::string& def) const;
  std::string get(const std::string& key, const char* def) const { return get(key, std::string(def)); }

  //! Under complete(): fails naming the first of `keys` that is missing (a section a truncated file lost).
  void check_complete(const std::vector<std::string>& keys) const;

  //! Fails if the map has keys not in `known` (catches typos in configs).
  void check_keys(const std::vector<std::string>& known) const;

  [[noreturn]] void fail(const std::string& reason) const;  //!< throws ConfigError for this key
  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }
  const YAML::Node& yaml() const { return node_; }

 private:
  ConfigNode child(const YAML::Node& node, std::string path) const;

  YAML::Node node_;
  std::string file_;
  std::string path_;
  bool complete_ = false;
};

//! Directory holding configs/: $JUGGLER_CONFIG_DIR, else PREFIX/share/juggler/configs beside an installed
//! binary (PREFIX/bin), else the source tree's configs/.
std::string config_dir();

}  // namespace juggler

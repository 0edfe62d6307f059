#include "daemon/common/config.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>

namespace juggler {

ConfigNode::ConfigNode(const YAML::Node& node, std::string file, std::string path)
    : node_(node), file_(std::move(file)), path_(std::move(path)) {}

ConfigNode ConfigNode::load_file(const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw ConfigError(file + ": cannot open the file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ": not valid YAML: " + e.what());
  }
  if (root.IsNull()) throw ConfigError(file + ": the file is empty");
  if (!root.IsMap()) throw ConfigError(file + ": expected a map of keys at the top level");
  return ConfigNode(root, file, "");
}

ConfigNode ConfigNode::complete() const {
  ConfigNode c = *this;
  c.complete_ = true;
  return c;
}

ConfigNode ConfigNode::child(const YAML::Node& node, std::string path) const {
  ConfigNode c(node, file_, std::move(path));
  c.complete_ = complete_;
  return c;
}

ConfigNode ConfigNode::parse(const std::string& text, const std::string& name) {
  try {
    return ConfigNode(YAML::Load(text), name, "");
  } catch (const YAML::Exception& e) {
    throw ConfigError(name + ": not valid YAML: " + e.what());
  }
}

void ConfigNode::fail(const std::string& reason) const {
  throw ConfigError(file_ + ": " + (path_.empty() ? std::string("(top level)") : path_) + ": " + reason);
}

bool ConfigNode::has(const std::string& key) const { return node_.IsMap() && node_[key]; }

ConfigNode ConfigNode::operator[](const std::string& key) const {
  const std::string key_path = path_.empty() ? key : path_ + "." + key;
  if (!node_.IsMap()) fail("expected a map holding '" + key + "'");
  YAML::Node n = node_[key];
  if (!n) ConfigNode(n, file_, key_path).fail("missing required key");
  return child(n, key_path);
}

ConfigNode ConfigNode::at(std::size_t i) const {
  if (!node_.IsSequence()) fail("expected a list");
  if (i >= node_.size()) fail("expected at least " + std::to_string(i + 1) + " elements");
  return child(node_[i], path_ + "[" + std::to_string(i) + "]");
}

std::size_t ConfigNode::size() const { return node_.IsSequence() ? node_.size() : 0; }

double ConfigNode::as_double() const {
  double v = 0;
  try {
    v = node_.as<double>();
  } catch (const YAML::Exception&) {
    fail("expected a number, found '" + (node_.IsScalar() ? node_.Scalar() : std::string("non-scalar")) +
         "'");
  }
  if (!std::isfinite(v)) fail("expected a finite number");
  return v;
}

int ConfigNode::as_int() const {
  try {
    return node_.as<int>();
  } catch (const YAML::Exception&) {
    fail("expected an integer, found '" + (node_.IsScalar() ? node_.Scalar() : std::string("non-scalar")) +
         "'");
  }
}

bool ConfigNode::as_bool() const {
  try {
    return node_.as<bool>();
  } catch (const YAML::Exception&) {
    fail("expected true or false, found '" + (node_.IsScalar() ? node_.Scalar() : std::string("non-scalar")) +
         "'");
  }
}

std::string ConfigNode::as_string() const {
  if (!node_.IsScalar()) fail("expected a string");
  return node_.Scalar();
}

std::vector<double> ConfigNode::as_doubles(std::size_t expected) const {
  if (!node_.IsSequence()) fail("expected a list of numbers");
  if (expected && node_.size() != expected)
    fail("expected " + std::to_string(expected) + " numbers, found " + std::to_string(node_.size()));
  std::vector<double> out;
  for (std::size_t i = 0; i < node_.size(); ++i) out.push_back(at(i).as_double());
  return out;
}

Eigen::Vector3d ConfigNode::as_vec3() const {
  auto v = as_doubles(3);
  return {v[0], v[1], v[2]};
}

double ConfigNode::get(const std::string& key, double def) const {
  return has(key) || complete_ ? (*this)[key].as_double() : def;
}
int ConfigNode::get(const std::string& key, int def) const {
  return has(key) || complete_ ? (*this)[key].as_int() : def;
}
bool ConfigNode::get(const std::string& key, bool def) const {
  return has(key) || complete_ ? (*this)[key].as_bool() : def;
}
std::string ConfigNode::get(const std::string& key, const std::string& def) const {
  return has(key) || complete_ ? (*this)[key].as_string() : def;
}

void ConfigNode::check_complete(const std::vector<std::string>& keys) const {
  if (!complete_) return;
  for (const auto& k : keys)
    if (!has(k)) (*this)[k];  // throws "missing required key"
}

void ConfigNode::check_keys(const std::vector<std::string>& known) const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    const auto k = kv.first.as<std::string>();
    bool ok = false;
    for (const auto& n : known) ok = ok || n == k;
    if (!ok) {
      std::string list;
      for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
      ConfigNode(kv.second, file_, path_.empty() ? k : path_ + "." + k)
          .fail("unknown key (known: " + list + ")");
    }
  }
}

std::string config_dir() {
  if (const char* d = std::getenv("JUGGLER_CONFIG_DIR")) return d;
  // an installed binary (cmake --install): PREFIX/bin/juggler-X reads PREFIX/share/juggler/configs
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / "share" / "juggler" / "configs";
    if (std::filesystem::is_directory(installed / "scenarios", ec)) return installed.string();
  }
  return std::string(JUGGLER_SOURCE_DIR) + "/configs";
}

}  // namespace juggler

// Parser for the LCM type grammar and lcm-gen's fingerprint.
#include "msgs/lcm_schema.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "msgs/embedded_msgs.hpp"

namespace juggler::lcmtypes {
namespace {

struct Token {
  std::string text;
  int line = 0;
};

//! Splits .lcm text into identifiers, numbers and punctuation, dropping // and /* */ comments.
std::vector<Token> tokenize(const std::string& s, const std::string& source) {
  std::vector<Token> out;
  int line = 1;
  size_t i = 0;
  auto is_ident = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.'; };
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (c == '/' && i + 1 < s.size() && s[i + 1] == '/') {
      while (i < s.size() && s[i] != '\n') ++i;
    } else if (c == '/' && i + 1 < s.size() && s[i + 1] == '*') {
      const int start = line;
      i += 2;
      while (i + 1 < s.size() && !(s[i] == '*' && s[i + 1] == '/')) {
        if (s[i] == '\n') ++line;
        ++i;
      }
      if (i + 1 >= s.size())
        throw ParseError(source + ":" + std::to_string(start) + ": unterminated /* comment");
      i += 2;
    } else if (std::string("{}[];,=").find(c) != std::string::npos) {
      out.push_back({std::string(1, c), line});
      ++i;
    } else if (is_ident(c) || c == '-' || c == '+') {
      const bool number = std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+';
      size_t j = i + 1;
      while (j < s.size() && (is_ident(s[j]) || (number && (s[j] == '-' || s[j] == '+') &&
                                                 (s[j - 1] == 'e' || s[j - 1] == 'E')))) {
        ++j;
      }
      out.push_back({s.substr(i, j - i), line});
      i = j;
    } else {
      throw ParseError(source + ":" + std::to_string(line) + ": unexpected character '" + std::string(1, c) +
                       "'");
    }
  }
  return out;
}

bool is_identifier(const std::string& t) {
  if (t.empty() || !(std::isalpha(static_cast<unsigned char>(t[0])) || t[0] == '_')) return false;
  return std::all_of(t.begin(), t.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

bool is_type_name(const std::string& t) {
  std::stringstream ss(t);
  std::string part;
  int parts = 0;
  while (std::getline(ss, part, '.')) {
    if (!is_identifier(part)) return false;
    ++parts;
  }
  return parts > 0 && t.back() != '.';
}

class Parser {
 public:
  Parser(std::vector<Token> tokens, std::string source) : t_(std::move(tokens)), source_(std::move(source)) {}

  std::vector<StructDef> parse() {
    std::vector<StructDef> out;
    std::string package;
    while (!at_end()) {
      if (peek() == "package") {
        next();
        package = expect_type_name("package name");
        expect(";");
      } else if (peek() == "struct") {
        next();
        out.push_back(parse_struct(package));
      } else {
        fail("expected 'package' or 'struct', found '" + peek() + "'");
      }
    }
    if (out.empty()) fail("no struct in file");
    return out;
  }

 private:
  StructDef parse_struct(const std::string& package) {
    StructDef def;
    def.package = package;
    def.source = source_;
    def.name = next();
    if (!is_identifier(def.name)) fail("bad struct name '" + def.name + "'");
    expect("{");
    while (peek() != "}") {
      if (at_end()) fail("missing '}' at end of struct " + def.name);
      if (peek() == "const") {
        next();
        parse_constants(def);
      } else {
        parse_members(def);
      }
    }
    next();
    if (def.members.empty()) fail("struct " + def.name + " has no members");
    return def;
  }

  void parse_constants(StructDef& def) {
    const std::string type = expect_type_name("constant type");
    const Primitive p = primitive_from_name(type);
    if (p == Primitive::kStruct || p == Primitive::kString || p == Primitive::kBoolean)
      fail("constant type must be an integer or floating type, found '" + type + "'");
    while (true) {
      Constant c;
      c.type = type;
      c.name = next();
      if (!is_identifier(c.name)) fail("bad constant name '" + c.name + "'");
      expect("=");
      c.value = next();
      def.constants.push_back(c);
      if (peek() == ",") {
        next();
        continue;
      }
      expect(";");
      return;
    }
  }

  void parse_members(StructDef& def) {
    const std::string type = expect_type_name("member type");
    while (true) {
      Member m;
      m.type = type;
      m.primitive = primitive_from_name(type);
      m.name = next();
      if (!is_identifier(m.name)) fail("bad member name '" + m.name + "'");
      for (const auto& other : def.members)
        if (other.name == m.name) fail("duplicate member '" + m.name + "' in " + def.name);
      while (peek() == "[") {
        next();
        Dimension d;
        d.size = next();
        if (d.size == "]") fail("empty array size for member '" + m.name + "'");
        d.variable = !std::isdigit(static_cast<unsigned char>(d.size[0]));
        if (d.variable) check_size_member(def, m.name, d.size);
        expect("]");
        m.dims.push_back(d);
      }
      def.members.push_back(m);
      if (peek() == ",") {
        next();
        continue;
      }
      expect(";");
      return;
    }
  }

  void check_size_member(const StructDef& def, const std::string& member, const std::string& size) {
    for (const auto& m : def.members) {
      if (m.name != size) continue;
      if (!m.dims.empty() || (m.primitive != Primitive::kInt8 && m.primitive != Primitive::kInt16 &&
                              m.primitive != Primitive::kInt32 && m.primitive != Primitive::kInt64))
        fail("array size '" + size + "' of member '" + member + "' must be a scalar integer member");
      return;
    }
    fail("array size '" + size + "' of member '" + member + "' is not an earlier member of " + def.name);
  }

  std::string expect_type_name(const std::string& what) {
    std::string t = next();
    if (!is_type_name(t)) fail("expected " + what + ", found '" + t + "'");
    return t;
  }
  void expect(const std::string& s) {
    const std::string t = at_end() ? "end of file" : t_[i_].text;
    if (t != s) fail("expected '" + s + "', found '" + t + "'");
    ++i_;
  }
  bool at_end() const { return i_ >= t_.size(); }
  std::string peek() const { return at_end() ? "" : t_[i_].text; }
  std::string next() {
    if (at_end()) fail("unexpected end of file");
    return t_[i_++].text;
  }
  [[noreturn]] void fail(const std::string& msg) const {
    const int line = t_.empty() ? 1 : t_[std::min(i_, t_.size() - 1)].line;
    throw ParseError(source_ + ":" + std::to_string(line) + ": " + msg);
  }

  std::vector<Token> t_;
  std::string source_;
  size_t i_ = 0;
};

int64_t hash_update(int64_t v, char c) {
  const auto shifted = static_cast<int64_t>(static_cast<uint64_t>(v) << 8);
  return static_cast<int64_t>(static_cast<uint64_t>(shifted ^ (v >> 55)) +
                              static_cast<uint64_t>(static_cast<int64_t>(c)));
}

int64_t hash_string(int64_t v, const std::string& s) {
  v = hash_update(v, static_cast<char>(s.size()));
  for (char c : s) v = hash_update(v, c);
  return v;
}

}  // namespace

Primitive primitive_from_name(const std::string& t) {
  static const std::map<std::string, Primitive> kNames = {
      {"int8_t", Primitive::kInt8},   {"int16_t", Primitive::kInt16}, {"int32_t", Primitive::kInt32},
      {"int64_t", Primitive::kInt64}, {"byte", Primitive::kByte},     {"float", Primitive::kFloat},
      {"double", Primitive::kDouble}, {"string", Primitive::kString}, {"boolean", Primitive::kBoolean}};
  const auto it = kNames.find(t);
  return it == kNames.end() ? Primitive::kStruct : it->second;
}

std::vector<StructDef> parse_lcm(const std::string& text, const std::string& source_name) {
  return Parser(tokenize(text, source_name), source_name).parse();
}

uint64_t base_hash(const StructDef& def) {
  int64_t v = 0x12345678;
  for (const auto& m : def.members) {
    v = hash_string(v, m.name);
    if (m.primitive != Primitive::kStruct) v = hash_string(v, m.type);
    v = hash_update(v, static_cast<char>(m.dims.size()));
    for (const auto& d : m.dims) {
      v = hash_update(v, d.variable ? 1 : 0);  // lcmgen: LCM_CONST = 0, LCM_VAR = 1
      v = hash_string(v, d.size);
    }
  }
  return static_cast<uint64_t>(v);
}

void TypeRegistry::add(const StructDef& def) {
  const std::string name = def.full_name();
  if (by_name_.count(name))
    throw std::invalid_argument("LCM type " + name + " defined twice (" + def.source + ")");
  by_name_[name] = defs_.size();
  defs_.push_back(def);
  hashes_valid_ = false;
}

void TypeRegistry::load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read LCM type file " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  for (const auto& def : parse_lcm(ss.str(), path)) add(def);
}

int TypeRegistry::load_directory(const std::string& dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw std::runtime_error("LCM type directory " + dir + " does not exist");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".lcm") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  const size_t before = defs_.size();
  for (const auto& f : files) load_file(f);
  return static_cast<int>(defs_.size() - before);
}

void TypeRegistry::validate() const {
  for (const auto& d : defs_)
    for (const auto& m : d.members)
      if (m.primitive == Primitive::kStruct && !resolve(m.type, d))
        throw std::runtime_error(d.source + ": member '" + m.name + "' of " + d.full_name() +
                                 " has unknown type '" + m.type + "'");
}

const StructDef* TypeRegistry::find(const std::string& full_name) const {
  const auto it = by_name_.find(full_name);
  return it == by_name_.end() ? nullptr : &defs_[it->second];
}

const StructDef* TypeRegistry::resolve(const std::string& type, const StructDef& scope) const {
  if (type.find('.') != std::string::npos || scope.package.empty()) return find(type);
  return find(scope.package + "." + type);
}

uint64_t TypeRegistry::compute_hash(const StructDef& def, std::vector<const StructDef*>& parents) const {
  if (std::find(parents.begin(), parents.end(), &def) != parents.end()) return 0;  // recursive type
  parents.push_back(&def);
  uint64_t hash = base_hash(def);
  for (const auto& m : def.members) {
    if (m.primitive != Primitive::kStruct) continue;
    const StructDef* sub = resolve(m.type, def);
    if (!sub) throw std::runtime_error("unknown LCM type '" + m.type + "' in " + def.full_name());
    hash += compute_hash(*sub, parents);
  }
  parents.pop_back();
  return (hash << 1) + ((hash >> 63) & 1);
}

int64_t TypeRegistry::fingerprint(const StructDef& def) const {
  std::vector<const StructDef*> parents;
  return static_cast<int64_t>(compute_hash(def, parents));
}

const StructDef* TypeRegistry::by_fingerprint(int64_t hash) const {
  if (!hashes_valid_) {
    by_hash_.clear();
    for (size_t i = 0; i < defs_.size(); ++i) by_hash_.emplace(fingerprint(defs_[i]), i);
    hashes_valid_ = true;
  }
  const auto it = by_hash_.find(hash);
  return it == by_hash_.end() ? nullptr : &defs_[it->second];
}

TypeRegistry load_project_types(const std::string& dir) {
  TypeRegistry reg;
  if (dir.empty()) {
    for (const auto& [name, text] : msgs::embedded_lcm_files())
      for (const auto& def : parse_lcm(text, "built-in " + name)) reg.add(def);
  } else {
    reg.load_directory(dir);
  }
  reg.validate();
  return reg;
}

}  // namespace juggler::lcmtypes

// Runtime model of LCM type definitions: a parser for the .lcm grammar and a registry that computes each
// type's fingerprint exactly as lcm-gen does (lcm-proj/lcm lcmgen.c, lcm_struct_hash + nested rotation).
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace juggler::lcmtypes {

//! A .lcm file that does not follow the grammar; what() names file, line and what was expected.
class ParseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! LCM primitive types; kStruct for a member whose type is another struct.
enum class Primitive { kInt8, kInt16, kInt32, kInt64, kByte, kFloat, kDouble, kString, kBoolean, kStruct };

//! Primitive for an LCM type name ("int32_t", "double", ...), kStruct if it is not primitive.
Primitive primitive_from_name(const std::string& type_name);

//! One array dimension: a literal size ("3") or the name of an earlier integer member ("num_joints").
struct Dimension {
  bool variable = false;  //!< true when `size` names a member
  std::string size;       //!< literal or member name, as written
};

//! One struct member.
struct Member {
  std::string name;
  std::string type;  //!< as written, e.g. "double" or "header_t" or "drake.lcmt_header"
  Primitive primitive = Primitive::kStruct;
  std::vector<Dimension> dims;  //!< empty for a scalar
};

//! One constant (`const int8_t A = 1, B = 2;` gives two).
struct Constant {
  std::string name;
  std::string type;
  std::string value;  //!< as written
};

//! One struct definition.
struct StructDef {
  std::string package;  //!< may be empty
  std::string name;
  std::vector<Member> members;
  std::vector<Constant> constants;
  std::string source;  //!< file it came from
  //! "package.name" (or "name" without package).
  std::string full_name() const { return package.empty() ? name : package + "." + name; }
};

//! Parses the text of one .lcm file (any number of structs); throws ParseError naming `source_name` and line.
std::vector<StructDef> parse_lcm(const std::string& text, const std::string& source_name);

//! The hash lcm-gen computes for a struct on its own (members only, before adding nested types).
uint64_t base_hash(const StructDef& def);

//! A set of struct definitions with fingerprint lookup.
class TypeRegistry {
 public:
  //! Adds a definition; throws std::invalid_argument on a duplicate full name.
  void add(const StructDef& def);
  //! Parses and adds every struct of one .lcm file; throws ParseError / std::runtime_error.
  void load_file(const std::string& path);
  //! Loads every *.lcm file of a directory (sorted); returns how many structs were added.
  int load_directory(const std::string& dir);
  //! Checks every struct-typed member resolves to a known type; throws std::runtime_error naming it.
  void validate() const;

  //! Definition by full name ("juggler.iiwa_status_t"), nullptr if unknown.
  const StructDef* find(const std::string& full_name) const;
  //! Resolves a member type written inside `scope` ("header_t" -> "juggler.header_t"); nullptr if unknown.
  const StructDef* resolve(const std::string& type, const StructDef& scope) const;
  //! The fingerprint lcm-gen's getHash() returns for this type (as the int64 on the wire).
  int64_t fingerprint(const StructDef& def) const;
  //! Definition whose fingerprint is `hash`, nullptr if none (first loaded wins on identical layouts).
  const StructDef* by_fingerprint(int64_t hash) const;
  //! All definitions, in load order.
  const std::vector<StructDef>& all() const { return defs_; }

 private:
  uint64_t compute_hash(const StructDef& def, std::vector<const StructDef*>& parents) const;

  std::vector<StructDef> defs_;
  std::map<std::string, size_t> by_name_;
  mutable std::map<int64_t, size_t> by_hash_;
  mutable bool hashes_valid_ = false;
};

//! A registry of the project's message types: those built into this binary (msgs/*.lcm as they were at build
//! time), or the *.lcm files of `dir` when not empty; throws on a bad definition.
TypeRegistry load_project_types(const std::string& dir = "");

}  // namespace juggler::lcmtypes

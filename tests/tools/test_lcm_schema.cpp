// The .lcm parser and lcm-gen's fingerprint, checked against the generated C++ of every project type.
#include <gtest/gtest.h>

#include "all_msgs.hpp"
#include "msgs/lcm_schema.hpp"

using namespace juggler::lcmtypes;

TEST(LcmSchema, FingerprintOfEveryProjectTypeMatchesGeneratedGetHash) {
  const TypeRegistry reg = load_project_types();
  const auto generated = all_generated_hashes();
  ASSERT_GE(generated.size(), 20u);
  EXPECT_EQ(reg.all().size(), generated.size());
  for (const auto& [name, hash] : generated) {
    const StructDef* def = reg.find(name);
    ASSERT_NE(def, nullptr) << name << " not parsed";
    EXPECT_EQ(reg.fingerprint(*def), hash) << name;
    EXPECT_EQ(reg.by_fingerprint(hash), def) << name;
  }
}

TEST(LcmSchema, ParsesTheWholeGrammar) {
  const std::string text = R"(
    package demo;  /* block
                      comment */
    // line comment
    struct inner_t { int16_t a; string s; }
    struct outer_t
    {
      int64_t utime;
      int32_t n, m;                 // two members in one declaration
      double grid[n][3];            // variable then fixed
      float fixed[2][2];
      byte raw[m];
      boolean flags[4];
      inner_t items[n];
      demo.inner_t one;
      int8_t k;
      const int8_t A = 1, B = -2;
      const double PI = 3.14159, SMALL = 1e-3;
      const int64_t BIG = 0x7fffffffffffffff;
    }
  )";
  const auto defs = parse_lcm(text, "inline.lcm");
  ASSERT_EQ(defs.size(), 2u);
  const StructDef& o = defs[1];
  EXPECT_EQ(o.full_name(), "demo.outer_t");
  ASSERT_EQ(o.members.size(), 10u);
  EXPECT_EQ(o.members[1].name, "n");
  EXPECT_EQ(o.members[2].name, "m");
  ASSERT_EQ(o.members[3].dims.size(), 2u);
  EXPECT_TRUE(o.members[3].dims[0].variable);
  EXPECT_EQ(o.members[3].dims[0].size, "n");
  EXPECT_FALSE(o.members[3].dims[1].variable);
  EXPECT_EQ(o.members[3].dims[1].size, "3");
  EXPECT_EQ(o.members[7].primitive, Primitive::kStruct);
  ASSERT_EQ(o.constants.size(), 5u);
  EXPECT_EQ(o.constants[1].value, "-2");
  EXPECT_EQ(o.constants[3].value, "1e-3");
  TypeRegistry reg;
  for (const auto& d : defs) reg.add(d);
  EXPECT_NO_THROW(reg.validate());
  EXPECT_EQ(reg.resolve("inner_t", o), reg.find("demo.inner_t"));
}

TEST(LcmSchema, FingerprintIgnoresNamesButNotLayout) {
  const auto a = parse_lcm("package p; struct a_t { int32_t n; double x[n]; }", "a");
  const auto b = parse_lcm("package q; struct b_t { int32_t n; double x[n]; }", "b");
  const auto c = parse_lcm("package p; struct c_t { int32_t n; float x[n]; }", "c");
  const auto d = parse_lcm("package p; struct d_t { int32_t num; double x[num]; }", "d");
  EXPECT_EQ(base_hash(a[0]), base_hash(b[0]));
  EXPECT_NE(base_hash(a[0]), base_hash(c[0]));
  EXPECT_NE(base_hash(a[0]), base_hash(d[0]));
}

TEST(LcmSchema, BadInputNamesFileLineAndProblem) {
  auto error_of = [](const std::string& text) {
    try {
      parse_lcm(text, "bad.lcm");
    } catch (const ParseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("struct s { int32_t a }").find("bad.lcm:1: expected ';'"), std::string::npos);
  EXPECT_NE(error_of("struct s {\n double x[n];\n}").find("bad.lcm:2: array size 'n'"), std::string::npos);
  EXPECT_NE(error_of("struct s { double n; int8_t x[n]; }").find("scalar integer"), std::string::npos);
  EXPECT_NE(error_of("struct s { int8_t a; int8_t a; }").find("duplicate member 'a'"), std::string::npos);
  EXPECT_NE(error_of("struct s { int8_t a;").find("missing '}'"), std::string::npos);
  EXPECT_NE(error_of("package p;").find("no struct"), std::string::npos);
  EXPECT_NE(error_of("/* open").find("unterminated"), std::string::npos);
  EXPECT_NE(error_of("struct s { const string X = 1; int8_t a; }").find("constant type"), std::string::npos);

  TypeRegistry reg;
  reg.add(parse_lcm("package p; struct s { missing_t m; }", "u.lcm")[0]);
  EXPECT_THROW(reg.validate(), std::runtime_error);
  EXPECT_THROW(reg.add(parse_lcm("package p; struct s { int8_t a; }", "v.lcm")[0]), std::invalid_argument);
  EXPECT_THROW(load_project_types("/nonexistent/dir"), std::runtime_error);
}

TEST(LcmSchema, TheBuiltInTypesAreTheSourceTreesMsgs) {
  // the binaries check messages against the schema built into them (no source tree at run time): it must be
  // the msgs/ it was built from, type for type
  const TypeRegistry built_in = load_project_types();
  const TypeRegistry source = load_project_types(std::string(JUGGLER_SOURCE_DIR) + "/msgs");
  ASSERT_EQ(built_in.all().size(), source.all().size());
  for (const auto& def : source.all()) {
    const StructDef* b = built_in.find(def.full_name());
    ASSERT_NE(b, nullptr) << def.full_name();
    EXPECT_EQ(built_in.fingerprint(*b), source.fingerprint(def)) << def.full_name();
  }
}

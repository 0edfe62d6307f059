#include "msgs/lcm_check.hpp"

#include <cstdio>
#include <memory>
#include <vector>

namespace juggler::lcmtypes {
namespace {

size_t primitive_size(Primitive p) {
  switch (p) {
    case Primitive::kInt8:
    case Primitive::kByte:
    case Primitive::kBoolean:
      return 1;
    case Primitive::kInt16:
      return 2;
    case Primitive::kInt32:
    case Primitive::kFloat:
      return 4;
    case Primitive::kInt64:
    case Primitive::kDouble:
      return 8;
    case Primitive::kString:
    case Primitive::kStruct:
      break;
  }
  return 0;
}

class Walker {
 public:
  Walker(const TypeRegistry& reg, const uint8_t* d, size_t n) : reg_(reg), d_(d), n_(n) {}

  // Walks one struct; false with why_ set when a length does not fit.
  bool walk(const StructDef& def, int depth) {
    if (depth > 32) return fail(def.full_name() + ": nested deeper than 32");
    std::map<std::string, int64_t> ints;  // this struct's integer members, for variable dimensions
    for (const auto& m : def.members) {
      uint64_t count = 1;
      for (const auto& dim : m.dims) {
        int64_t k;
        if (dim.variable) {
          const auto it = ints.find(dim.size);
          if (it == ints.end())
            return fail(def.full_name() + "." + m.name + ": size " + dim.size + " unknown");
          k = it->second;
        } else {
          k = std::stoll(dim.size);
        }
        if (k < 0) return fail(def.full_name() + "." + m.name + ": negative size " + std::to_string(k));
        if (k > 0 && count > (n_ - pos_ + 1) * 8)
          return fail(def.full_name() + "." + m.name + ": sizes overflow");
        count *= static_cast<uint64_t>(k);
      }
      if (m.primitive == Primitive::kStruct) {
        const StructDef* sub = reg_.resolve(m.type, def);
        if (!sub) return fail(def.full_name() + "." + m.name + ": unknown type " + m.type);
        if (count > n_ - pos_ && !sub->members.empty())  // every struct with members takes at least a byte
          return fail(def.full_name() + "." + m.name + ": " + std::to_string(count) + " structs in " +
                      std::to_string(n_ - pos_) + " bytes");
        for (uint64_t i = 0; i < count && !sub->members.empty(); ++i)
          if (!walk(*sub, depth + 1)) return false;
      } else if (m.primitive == Primitive::kString) {
        if (count > (n_ - pos_) / 4) return fail(def.full_name() + "." + m.name + ": too many strings");
        for (uint64_t i = 0; i < count; ++i) {
          int64_t len;
          if (!read(4, &len)) return fail(def.full_name() + "." + m.name + ": truncated string length");
          len = static_cast<int32_t>(len);
          if (len < 1 || static_cast<uint64_t>(len) > n_ - pos_)
            return fail(def.full_name() + "." + m.name + ": string length " + std::to_string(len) + " with " +
                        std::to_string(n_ - pos_) + " bytes left");
          pos_ += static_cast<size_t>(len);
        }
      } else {
        const size_t sz = primitive_size(m.primitive);
        if (m.dims.empty() && m.primitive != Primitive::kFloat && m.primitive != Primitive::kDouble &&
            m.primitive != Primitive::kBoolean) {
          int64_t v;
          if (!read(sz, &v)) return fail(def.full_name() + "." + m.name + ": truncated");
          // sign-extend: counts are signed in LCM
          if (sz < 8) {
            const int shift = static_cast<int>(64 - 8 * sz);
            v = static_cast<int64_t>(static_cast<uint64_t>(v) << shift) >> shift;
          }
          ints[m.name] = v;
          continue;
        }
        if (count > (n_ - pos_) / sz)
          return fail(def.full_name() + "." + m.name + ": " + std::to_string(count) + " elements of " +
                      std::to_string(sz) + " bytes in " + std::to_string(n_ - pos_));
        pos_ += static_cast<size_t>(count) * sz;
      }
    }
    return true;
  }
  size_t pos() const { return pos_; }
  const std::string& why() const { return why_; }

 private:
  bool read(size_t bytes, int64_t* v) {
    if (n_ - pos_ < bytes) return false;
    uint64_t u = 0;
    for (size_t i = 0; i < bytes; ++i) u = (u << 8) | d_[pos_ + i];
    pos_ += bytes;
    *v = static_cast<int64_t>(u);
    return true;
  }
  bool fail(std::string why) {
    why_ = std::move(why);
    return false;
  }
  const TypeRegistry& reg_;
  const uint8_t* d_;
  size_t n_;
  size_t pos_ = 0;
  std::string why_;
};

}  // namespace

LengthChecker::LengthChecker(const TypeRegistry& reg) : reg_(reg) {
  for (const auto& d : reg.all()) by_hash_.emplace(reg.fingerprint(d), &d);
}

std::string LengthChecker::check(const void* data, size_t size) const {
  if (size < 8) return "shorter than a fingerprint";
  const auto* d = static_cast<const uint8_t*>(data);
  uint64_t h = 0;
  for (int i = 0; i < 8; ++i) h = (h << 8) | d[i];
  const auto it = by_hash_.find(static_cast<int64_t>(h));
  if (it == by_hash_.end()) return "unknown fingerprint";
  Walker w(reg_, d + 8, size - 8);
  if (!w.walk(*it->second, 0)) return w.why();
  if (w.pos() != size - 8)
    return std::to_string(size - 8 - w.pos()) + " bytes left over after " + it->second->full_name();
  return "";
}

const LengthChecker* project_length_checker() {
  struct Holder {
    std::unique_ptr<TypeRegistry> reg;
    std::unique_ptr<LengthChecker> checker;
  };
  static const Holder h = [] {
    Holder x;
    try {
      x.reg = std::make_unique<TypeRegistry>(load_project_types());
      x.checker = std::make_unique<LengthChecker>(*x.reg);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "juggler: cannot load the built-in message schema: %s\n", e.what());
    }
    return x;
  }();
  return h.checker.get();
}

}  // namespace juggler::lcmtypes

// Generic LCM decoder: big-endian primitives, strings with length and NUL, nested and multi-dim arrays.
#include "tools/lcmtypes/lcm_decode.hpp"

#include <cstring>

namespace juggler::lcmtypes {
namespace {

class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : d_(data), n_(size) {}

  uint64_t be(size_t bytes, const std::string& path) {
    need(bytes, path);
    uint64_t v = 0;
    for (size_t i = 0; i < bytes; ++i) v = (v << 8) | d_[pos_ + i];
    pos_ += bytes;
    return v;
  }

  std::string str(const std::string& path) {
    const auto len = static_cast<int32_t>(be(4, path));
    if (len <= 0)
      throw DecodeError(path + ": string length " + std::to_string(len) + " at byte " +
                        std::to_string(pos_ - 4));
    need(static_cast<size_t>(len), path);
    std::string s(reinterpret_cast<const char*>(d_ + pos_), static_cast<size_t>(len) - 1);
    pos_ += static_cast<size_t>(len);
    return s;
  }

  size_t pos() const { return pos_; }

 private:
  void need(size_t bytes, const std::string& path) const {
    if (pos_ + bytes > n_)
      throw DecodeError(path + ": needs " + std::to_string(bytes) + " bytes at offset " +
                        std::to_string(pos_) + " but the message has " + std::to_string(n_));
  }
  const uint8_t* d_;
  size_t n_;
  size_t pos_ = 0;
};

Json read_primitive(Reader& r, Primitive p, const std::string& path) {
  switch (p) {
    case Primitive::kInt8:
      return static_cast<int8_t>(r.be(1, path));
    case Primitive::kByte:
      return static_cast<uint8_t>(r.be(1, path));
    case Primitive::kBoolean:
      return r.be(1, path) != 0;
    case Primitive::kInt16:
      return static_cast<int16_t>(r.be(2, path));
    case Primitive::kInt32:
      return static_cast<int32_t>(r.be(4, path));
    case Primitive::kInt64:
      return static_cast<int64_t>(r.be(8, path));
    case Primitive::kFloat: {
      const auto bits = static_cast<uint32_t>(r.be(4, path));
      float f;
      std::memcpy(&f, &bits, 4);
      return f;
    }
    case Primitive::kDouble: {
      const uint64_t bits = r.be(8, path);
      double d;
      std::memcpy(&d, &bits, 8);
      return d;
    }
    case Primitive::kString:
      return r.str(path);
    case Primitive::kStruct:
      break;
  }
  throw DecodeError(path + ": not a primitive");
}

class Decoder {
 public:
  Decoder(const TypeRegistry& reg, const DecodeOptions& opt, Reader& r) : reg_(reg), opt_(opt), r_(r) {}

  void decode(const StructDef& def, Json& out, const std::string& path, int depth) {
    if (depth > 32) throw DecodeError(path + ": nesting deeper than 32");
    out = Json::object();
    for (const auto& m : def.members) {
      const std::string mpath = path.empty() ? m.name : path + "." + m.name;
      std::vector<int64_t> sizes;
      for (const auto& d : m.dims) {
        int64_t n;
        if (d.variable) {
          const auto& v = out.at(d.size);
          n = v.get<int64_t>();
          if (n < 0) throw DecodeError(mpath + ": negative size " + d.size + " = " + std::to_string(n));
        } else {
          n = std::stoll(d.size);
        }
        sizes.push_back(n);
      }
      decode_member(m, def, sizes, 0, out[m.name], mpath, depth);
    }
  }

 private:
  void decode_member(const Member& m, const StructDef& scope, const std::vector<int64_t>& sizes, size_t dim,
                     Json& out, const std::string& path, int depth) {
    if (dim == sizes.size()) {
      if (m.primitive == Primitive::kStruct) {
        const StructDef* sub = reg_.resolve(m.type, scope);
        if (!sub) throw DecodeError(path + ": unknown type " + m.type);
        decode(*sub, out, path, depth + 1);
      } else {
        out = read_primitive(r_, m.primitive, path);
      }
      return;
    }
    out = Json::array();
    for (int64_t i = 0; i < sizes[dim]; ++i) {
      Json item;
      decode_member(m, scope, sizes, dim + 1, item, path + "[" + std::to_string(i) + "]", depth);
      if (static_cast<size_t>(i) < opt_.max_array) out.push_back(std::move(item));
    }
    if (static_cast<size_t>(sizes[dim]) > opt_.max_array)
      out.push_back("... " + std::to_string(sizes[dim] - static_cast<int64_t>(opt_.max_array)) + " more");
  }

  const TypeRegistry& reg_;
  const DecodeOptions& opt_;
  Reader& r_;
};

}  // namespace

size_t decode_struct(const TypeRegistry& reg, const StructDef& def, const uint8_t* data, size_t size,
                     Json& out, const DecodeOptions& opt) {
  Reader r(data, size);
  Decoder(reg, opt, r).decode(def, out, "", 0);
  return r.pos();
}

int64_t read_fingerprint(const void* data, size_t size) {
  Reader r(static_cast<const uint8_t*>(data), size);
  return static_cast<int64_t>(r.be(8, "fingerprint"));
}

DecodedMessage decode_message(const TypeRegistry& reg, const void* data, size_t size,
                              const DecodeOptions& opt) {
  DecodedMessage msg;
  msg.fingerprint = read_fingerprint(data, size);
  msg.type = reg.by_fingerprint(msg.fingerprint);
  if (!msg.type) return msg;
  const size_t used =
      decode_struct(reg, *msg.type, static_cast<const uint8_t*>(data) + 8, size - 8, msg.value, opt);
  if (used != size - 8)
    throw DecodeError(msg.type->full_name() + ": " + std::to_string(size - 8 - used) +
                      " bytes left over after decoding");
  return msg;
}

}  // namespace juggler::lcmtypes

// Spy: raw subscription to ".*", statistics per channel, generic decoding through the type registry.
#include "tools/spy/spy.hpp"

#include <chrono>
#include <cstdio>

namespace juggler::tools {

double now_seconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

Spy::Spy(lcm::LCM& lcm, const lcmtypes::TypeRegistry& reg, size_t decode_limit_bytes)
    : reg_(reg), decode_limit_bytes_(decode_limit_bytes) {
  lcm.subscribe(".*", &Spy::on_message, this);
}

void Spy::on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const double t = now_seconds();
  ChannelView& v = channels_[channel];
  v.stats.add(t, rbuf->data_size);
  const auto* bytes = static_cast<const uint8_t*>(rbuf->data);
  v.last_bytes.assign(bytes, bytes + rbuf->data_size);
  if (rbuf->data_size < 8) {
    v.type = "?";
    ++v.decode_errors;
    v.last_error = "message shorter than a fingerprint";
    return;
  }
  v.fingerprint = lcmtypes::read_fingerprint(rbuf->data, rbuf->data_size);
  const lcmtypes::StructDef* def = reg_.by_fingerprint(v.fingerprint);
  v.type = def ? def->full_name() : (channel == "LCM_SELF_TEST" ? "(LCM's udpm self test)" : "?");
  if (!def) return;
  // Decode every small message (to count decode errors); big ones (images) once per second.
  if (rbuf->data_size > decode_limit_bytes_) {
    double& last = last_decode_s_[channel];
    if (t - last < 1.0) return;
    last = t;
  }
  try {
    lcmtypes::DecodeOptions opt;
    opt.max_array = 0;
    lcmtypes::decode_message(reg_, rbuf->data, rbuf->data_size, opt);
    ++v.decoded;
  } catch (const lcmtypes::DecodeError& e) {
    ++v.decode_errors;
    v.last_error = e.what();
  }
}

lcmtypes::Json Spy::decode_last(const std::string& channel, size_t max_array) const {
  const auto it = channels_.find(channel);
  if (it == channels_.end() || it->second.last_bytes.size() < 8) return nullptr;
  lcmtypes::DecodeOptions opt;
  opt.max_array = max_array;
  try {
    const auto d =
        lcmtypes::decode_message(reg_, it->second.last_bytes.data(), it->second.last_bytes.size(), opt);
    return d.type ? d.value : lcmtypes::Json();
  } catch (const lcmtypes::DecodeError& e) {
    return {{"decode_error", e.what()}};
  }
}

nlohmann::json Spy::snapshot(double now_s, double elapsed_s) const {
  nlohmann::json chans = nlohmann::json::array();
  for (const auto& [name, v] : channels_) {
    char fp[24];
    std::snprintf(fp, sizeof fp, "0x%016llx", static_cast<unsigned long long>(v.fingerprint));
    chans.push_back({{"channel", name},
                     {"type", v.type},
                     {"fingerprint", fp},
                     {"count", v.stats.count()},
                     {"bytes", v.stats.total_bytes()},
                     {"rate_hz", v.stats.rate_hz(now_s)},
                     {"average_rate_hz", v.stats.average_rate_hz()},
                     {"bandwidth_bps", v.stats.bandwidth_bps(now_s)},
                     {"mean_interval_ms", v.stats.mean_interval_ms()},
                     {"jitter_ms", v.stats.jitter_ms()},
                     {"max_interval_ms", v.stats.max_interval_ms()},
                     {"decoded", v.decoded},
                     {"decode_errors", v.decode_errors},
                     {"last_error", v.last_error}});
  }
  return {{"seconds", elapsed_s}, {"channels", chans}};
}

namespace {
std::string human_rate(double bps) {
  char buf[32];
  if (bps >= 1e6)
    std::snprintf(buf, sizeof buf, "%.2f MB/s", bps / 1e6);
  else if (bps >= 1e3)
    std::snprintf(buf, sizeof buf, "%.1f kB/s", bps / 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.0f B/s", bps);
  return buf;
}
}  // namespace

std::vector<std::string> Spy::table(double now_s, int width) const {
  std::vector<std::string> lines;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-22s %-30s %10s %9s %11s %9s %9s %6s", "CHANNEL", "TYPE", "COUNT",
                "RATE Hz", "BANDWIDTH", "JITTER ms", "MAX ms", "ERRORS");
  lines.emplace_back(buf);
  for (const auto& [name, v] : channels_) {
    std::snprintf(buf, sizeof buf, "%-22.22s %-30.30s %10lld %9.1f %11s %9.3f %9.2f %6lld", name.c_str(),
                  v.type.c_str(), static_cast<long long>(v.stats.count()), v.stats.rate_hz(now_s),
                  human_rate(v.stats.bandwidth_bps(now_s)).c_str(), v.stats.jitter_ms(),
                  v.stats.max_interval_ms(), static_cast<long long>(v.decode_errors));
    lines.emplace_back(buf);
  }
  for (auto& l : lines)
    if (width > 0 && static_cast<int>(l.size()) > width) l.resize(static_cast<size_t>(width));
  return lines;
}

namespace {

std::string scalar_text(const lcmtypes::Json& v) {
  if (v.is_number_float()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v.get<double>());
    return buf;
  }
  return v.dump();
}

bool is_flat(const lcmtypes::Json& v) {
  if (!v.is_array()) return !v.is_object();
  for (const auto& e : v)
    if (e.is_object() || (e.is_array() && !is_flat(e))) return false;
  return true;
}

std::string flat_text(const lcmtypes::Json& v) {
  if (!v.is_array()) return scalar_text(v);
  std::string out = "[";
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + flat_text(v[i]);
  return out + "]";
}

void add_lines(const lcmtypes::Json& v, const std::string& indent, std::vector<std::string>& out) {
  for (const auto& [key, value] : v.items()) {
    if (is_flat(value)) {
      out.push_back(indent + key + ": " + flat_text(value));
    } else if (value.is_object()) {
      out.push_back(indent + key + ":");
      add_lines(value, indent + "  ", out);
    } else {
      for (size_t i = 0; i < value.size(); ++i) {
        out.push_back(indent + key + "[" + std::to_string(i) + "]:");
        if (value[i].is_object())
          add_lines(value[i], indent + "  ", out);
        else
          out.push_back(indent + "  " + flat_text(value[i]));
      }
    }
  }
}

}  // namespace

std::vector<std::string> field_lines(const lcmtypes::Json& value) {
  std::vector<std::string> out;
  if (value.is_object())
    add_lines(value, "  ", out);
  else
    out.push_back("  " + flat_text(value));
  return out;
}

}  // namespace juggler::tools

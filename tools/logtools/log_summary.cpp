// summarize_log: one pass over the log with the generic decoder; status messages are read by field name.
#include "tools/logtools/log_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "daemon/common/stats.hpp"
#include "tools/lcmtypes/lcm_decode.hpp"
#include "tools/lcmtypes/log_reader.hpp"
#include "tools/logtools/metadata.hpp"

namespace juggler::tools {
namespace {

using lcmtypes::Json;

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string hex(int64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

double num(const Json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : 0.0;
}
int64_t inum(const Json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<int64_t>() : 0;
}
std::string str(const Json& j, const char* key) {
  return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : "";
}

//! Accumulates what the status channels say.
struct StatusTracker {
  // controller
  int64_t controller_msgs = 0;
  std::vector<double> period_p50, compute_p50;
  double period_p99 = 0, period_max = 0, compute_p99 = 0, compute_max = 0;
  Json last_controller;
  // sim / fri / planner / perception
  Json last_sim_status, last_planner, last_perception;
  int last_fri_fault = 0;
};

}  // namespace

double ChannelSummary::rate_hz() const {
  return count < 2 || last_us <= first_us
             ? 0.0
             : 1e6 * static_cast<double>(count - 1) / static_cast<double>(last_us - first_us);
}

IntervalStats interval_stats(std::vector<double> v) {
  IntervalStats s;
  s.n = static_cast<int64_t>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  s.mean_ms = sum / static_cast<double>(v.size());
  s.p50_ms = v[stats::percentile_rank(v.size(), 0.5)];
  s.p99_ms = v[stats::percentile_rank(v.size(), 0.99)];
  s.max_ms = v.back();
  for (double x : v)
    if (x > 1.5 * s.p50_ms) ++s.late;
  return s;
}

std::string constant_name(const lcmtypes::TypeRegistry& reg, const std::string& type,
                          const std::string& prefix, int64_t value) {
  if (const auto* def = reg.find(type)) {
    for (const auto& c : def->constants) {
      if (c.name.rfind(prefix, 0) != 0) continue;
      try {
        if (std::stoll(c.value, nullptr, 0) == value) return c.name.substr(prefix.size());
      } catch (const std::exception&) {
      }
    }
  }
  return std::to_string(value);
}

LogSummary summarize_log(const std::string& path, const lcmtypes::TypeRegistry& reg) {
  LogSummary s;
  s.path = path;
  s.metadata = read_metadata(path);
  lcmtypes::LogReader reader(path);
  s.file_size = reader.file_size();
  StatusTracker st;
  std::vector<double> utime_deltas, wall_deltas;
  int64_t prev_utime = -1, prev_wall = -1, first_ts = -1, last_ts = 0, event_utime0 = -1;
  lcmtypes::DecodeOptions small;
  small.max_array = 64;

  while (const lcm::LogEvent* ev = reader.next()) {
    if (first_ts < 0) first_ts = ev->timestamp;
    last_ts = ev->timestamp;
    ChannelSummary& ch = s.channels[ev->channel];
    if (ch.count == 0) ch.first_us = ev->timestamp;
    ch.last_us = ev->timestamp;
    ++ch.count;
    ch.bytes += ev->datalen;
    if (ev->datalen < 8) {
      ++ch.decode_errors;
      continue;
    }
    const auto* data = static_cast<const uint8_t*>(ev->data);
    ch.fingerprint = lcmtypes::read_fingerprint(data, static_cast<size_t>(ev->datalen));
    const lcmtypes::StructDef* def = reg.by_fingerprint(ch.fingerprint);
    if (ev->channel == "LCM_SELF_TEST") ch.type = "(LCM's udpm self test)";
    if (!def) continue;
    ch.type = def->full_name();
    const std::string& type = ch.type;
    // The status channels are read where the README's channel table puts them (type and channel).
    static const std::map<std::string, std::string> kStatusChannels = {
        {"IIWA_STATUS", "juggler.iiwa_status_t"},
        {"SIM_EVENT", "juggler.sim_event_t"},
        {"CONTROLLER_STATUS", "juggler.controller_status_t"},
        {"SIM_STATUS", "juggler.sim_status_t"},
        {"IIWA_FRI_STATE", "juggler.fri_state_t"},
        {"PLANNER_STATUS", "juggler.planner_status_t"},
        {"PERCEPTION_STATUS", "juggler.perception_status_t"}};
    const auto known = kStatusChannels.find(ev->channel);
    const bool wanted = known != kStatusChannels.end() && known->second == type;
    const bool is_status = wanted && ev->channel == "IIWA_STATUS";
    if (!wanted && ev->datalen > 65536) continue;  // images: counted, not decoded
    const bool read_fields = wanted;
    Json m;
    try {
      m = lcmtypes::decode_message(reg, data, static_cast<size_t>(ev->datalen), small).value;
    } catch (const lcmtypes::DecodeError& e) {
      if (ch.decode_errors++ == 0)
        s.errors.push_back("channel " + ev->channel + ": cannot decode as " + type + ": " + e.what());
      continue;
    }
    if (is_status) {
      const int64_t u = inum(m, "utime");
      if (prev_utime >= 0) utime_deltas.push_back(1e-3 * static_cast<double>(u - prev_utime));
      if (prev_wall >= 0) wall_deltas.push_back(1e-3 * static_cast<double>(ev->timestamp - prev_wall));
      prev_utime = u;
      prev_wall = ev->timestamp;
    } else if (!read_fields) {
      continue;
    } else if (type == "juggler.sim_event_t") {
      const std::string name = constant_name(reg, type, "TYPE_", inum(m, "type"));
      ++s.sim_events[name];
      const int64_t u = inum(m, "utime");
      if (event_utime0 < 0) event_utime0 = u;
      if (s.event_list.size() < 200)
        s.event_list.push_back(
            {{"utime", u}, {"type", name}, {"ball_id", inum(m, "ball_id")}, {"detail", str(m, "detail")}});
      if (name == "FAULT" || name == "ARM_COLLISION")
        s.errors.push_back("sim event " + name + " at utime " + std::to_string(u) + ": " + str(m, "detail"));
    } else if (type == "juggler.controller_status_t") {
      ++st.controller_msgs;
      st.period_p50.push_back(num(m, "period_us_p50"));
      st.compute_p50.push_back(num(m, "compute_us_p50"));
      st.period_p99 = std::max(st.period_p99, num(m, "period_us_p99"));
      st.period_max = std::max(st.period_max, num(m, "period_us_max"));
      st.compute_p99 = std::max(st.compute_p99, num(m, "compute_us_p99"));
      st.compute_max = std::max(st.compute_max, num(m, "compute_us_max"));
      st.last_controller = m;
    } else if (type == "juggler.sim_status_t") {
      st.last_sim_status = m;
    } else if (type == "juggler.fri_state_t") {
      const int fault = static_cast<int>(inum(m, "fault"));
      if (fault != 0 && fault != st.last_fri_fault)
        s.errors.push_back("FRI fault " + constant_name(reg, type, "FAULT_", fault) + " at utime " +
                           std::to_string(inum(m, "utime")) + ": " + str(m, "fault_detail"));
      st.last_fri_fault = fault;
    } else if (type == "juggler.planner_status_t") {
      st.last_planner = m;
    } else if (type == "juggler.perception_status_t") {
      st.last_perception = m;
    }
  }
  s.events = reader.events_read();
  s.duration_s = first_ts < 0 ? 0.0 : 1e-6 * static_cast<double>(last_ts - first_ts);
  s.status_utime = interval_stats(utime_deltas);
  s.status_wall = interval_stats(wall_deltas);
  s.damaged = reader.damaged();
  s.damage = reader.damage_description();

  for (const auto& [name, ch] : s.channels)
    if (ch.type == "?" && name != "LCM_SELF_TEST")
      s.errors.push_back("channel " + name + ": " + std::to_string(ch.count) + " messages of unknown type " +
                         hex(ch.fingerprint) + " (not in the type definitions; changed since recording?)");
  if (st.controller_msgs > 0) {
    auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v.empty() ? 0.0 : v[v.size() / 2];
    };
    const Json& c = st.last_controller;
    s.controller = {
        {"reports", st.controller_msgs},
        {"period_us_p50", median(st.period_p50)},
        {"period_us_p99", st.period_p99},
        {"period_us_max", st.period_max},
        {"compute_us_p50", median(st.compute_p50)},
        {"compute_us_p99", st.compute_p99},
        {"compute_us_max", st.compute_max},
        {"cycles", inum(c, "cycles")},
        {"missed_cycles", inum(c, "missed_cycles")},
        {"plans_accepted", inum(c, "plans_accepted")},
        {"plans_rejected", inum(c, "plans_rejected")},
        {"messages_rejected", inum(c, "messages_rejected")},
        {"faults", inum(c, "faults")},
        {"lifecycle", constant_name(reg, "juggler.controller_status_t", "LIFECYCLE_", inum(c, "lifecycle"))}};
    if (inum(c, "faults") > 0)
      s.errors.push_back("controller: " + std::to_string(inum(c, "faults")) +
                         " faults; last: " + str(c, "last_fault"));
    if (inum(c, "plans_rejected") > 0 || inum(c, "messages_rejected") > 0)
      s.errors.push_back("controller: rejected " + std::to_string(inum(c, "plans_rejected")) + " plans and " +
                         std::to_string(inum(c, "messages_rejected")) + " messages; last plan: " +
                         str(c, "last_rejection") + "; last message: " + str(c, "last_message_rejection"));
  }
  if (!st.last_sim_status.is_null()) {
    const Json& ss = st.last_sim_status;
    int64_t total = 0;
    std::string per;
    if (ss.contains("rejected_channel"))
      for (size_t i = 0; i < ss["rejected_channel"].size() && i < ss["rejected_count"].size(); ++i) {
        if (!ss["rejected_count"][i].is_number()) continue;
        const int64_t n = ss["rejected_count"][i].get<int64_t>();
        total += n;
        if (n > 0)
          per += (per.empty() ? "" : ", ") + ss["rejected_channel"][i].get<std::string>() + " " +
                 std::to_string(n);
      }
    if (total > 0)
      s.errors.push_back("sim rejected " + std::to_string(total) + " messages (" + per +
                         "); last: " + str(ss, "last_rejection"));
    if (inum(ss, "overruns") > 0)
      s.errors.push_back("sim: " + std::to_string(inum(ss, "overruns")) + " real-time overruns");
  }
  if (!st.last_planner.is_null() && inum(st.last_planner, "failures") > 0)
    s.errors.push_back("planner: " + std::to_string(inum(st.last_planner, "failures")) +
                       " failed solves; last: " + str(st.last_planner, "last_message"));
  if (!st.last_perception.is_null() && inum(st.last_perception, "frames_rejected") > 0)
    s.errors.push_back("perception: " + std::to_string(inum(st.last_perception, "frames_rejected")) +
                       " frames rejected; last: " + str(st.last_perception, "last_message"));
  if (s.damaged) s.errors.push_back(s.damage);
  return s;
}

nlohmann::json to_json(const LogSummary& s) {
  nlohmann::json chans = nlohmann::json::object();
  for (const auto& [name, c] : s.channels)
    chans[name] = {{"type", c.type},         {"fingerprint", hex(c.fingerprint)},
                   {"count", c.count},       {"bytes", c.bytes},
                   {"rate_hz", c.rate_hz()}, {"decode_errors", c.decode_errors}};
  auto iv = [](const IntervalStats& i) {
    return nlohmann::json{{"n", i.n},           {"mean_ms", i.mean_ms}, {"p50_ms", i.p50_ms},
                          {"p99_ms", i.p99_ms}, {"max_ms", i.max_ms},   {"late", i.late}};
  };
  auto count = [&](const char* k) { return s.sim_events.count(k) ? s.sim_events.at(k) : 0; };
  return {{"log", s.path},
          {"file_bytes", s.file_size},
          {"events", s.events},
          {"duration_s", s.duration_s},
          {"complete", !s.damaged},
          {"damage", s.damage},
          {"channels", chans},
          {"catches", count("CATCH")},
          {"releases", count("RELEASE")},
          {"drops", count("DROP")},
          {"sim_events", s.sim_events},
          {"event_list", s.event_list},
          {"controller", s.controller},
          {"iiwa_status_period_utime", iv(s.status_utime)},
          {"iiwa_status_period_wall", iv(s.status_wall)},
          {"errors", s.errors},
          {"metadata", s.metadata.is_null()
                           ? nlohmann::json()
                           : nlohmann::json{{"start_time_utc", s.metadata.value("start_time_utc", "")},
                                            {"git", s.metadata.value("git", nlohmann::json())},
                                            {"scenario", s.metadata.contains("scenario") &&
                                                                 s.metadata["scenario"].is_object()
                                                             ? s.metadata["scenario"].value("path", "")
                                                             : ""}}}};
}

std::string to_text(const LogSummary& s) {
  std::ostringstream o;
  o << "log " << s.path << ": " << s.events << " messages, " << fmt("%.3f", s.duration_s) << " s, "
    << fmt("%.2f", s.file_size / 1e6) << " MB" << (s.damaged ? "  (DAMAGED)" : "") << "\n";
  if (!s.metadata.is_null()) {
    o << "recorded " << s.metadata.value("start_time_utc", "?") << " from revision "
      << s.metadata.value("git", nlohmann::json::object()).value("describe", "?");
    if (s.metadata.contains("scenario") && s.metadata["scenario"].is_object())
      o << ", scenario " << s.metadata["scenario"].value("path", "?");
    o << "\n";
  }
  if (s.damaged) o << "WARNING: " << s.damage << "; the figures below cover the readable part\n";
  char buf[256];
  o << "\nchannels\n";
  std::snprintf(buf, sizeof buf, "  %-24s %-30s %9s %9s %11s\n", "CHANNEL", "TYPE", "COUNT", "RATE Hz", "MB");
  o << buf;
  for (const auto& [name, c] : s.channels) {
    std::snprintf(buf, sizeof buf, "  %-24.24s %-30.30s %9lld %9.1f %11.3f\n", name.c_str(), c.type.c_str(),
                  static_cast<long long>(c.count), c.rate_hz(), static_cast<double>(c.bytes) / 1e6);
    o << buf;
  }
  auto count = [&](const char* k) { return s.sim_events.count(k) ? s.sim_events.at(k) : 0; };
  o << "\nsimulator events: " << count("CATCH") << " catches, " << count("RELEASE") << " releases, "
    << count("DROP") << " drops";
  for (const auto& [k, n] : s.sim_events)
    if (k != "CATCH" && k != "RELEASE" && k != "DROP") o << ", " << n << " " << k;
  o << "\n";
  auto iv = [&](const char* what, const IntervalStats& i) {
    if (i.n == 0) return;
    std::snprintf(buf, sizeof buf, "  %-22s n %lld  mean %.3f  p50 %.3f  p99 %.3f  max %.3f ms  late %lld\n",
                  what, static_cast<long long>(i.n), i.mean_ms, i.p50_ms, i.p99_ms, i.max_ms,
                  static_cast<long long>(i.late));
    o << buf;
  };
  if (s.status_utime.n > 0) {
    o << "\nIIWA_STATUS period\n";
    iv("robot clock (utime)", s.status_utime);
    iv("arrival (wall)", s.status_wall);
  }
  if (!s.controller.is_null()) {
    const auto& c = s.controller;
    std::snprintf(buf, sizeof buf,
                  "\ncontroller (%lld reports, %s)\n  period  p50 %.1f  p99 %.1f  max %.1f us\n"
                  "  compute p50 %.1f  p99 %.1f  max %.1f us\n  cycles %lld  missed %lld  faults %lld\n",
                  static_cast<long long>(c["reports"].get<int64_t>()),
                  c["lifecycle"].get<std::string>().c_str(), c["period_us_p50"].get<double>(),
                  c["period_us_p99"].get<double>(), c["period_us_max"].get<double>(),
                  c["compute_us_p50"].get<double>(), c["compute_us_p99"].get<double>(),
                  c["compute_us_max"].get<double>(), static_cast<long long>(c["cycles"].get<int64_t>()),
                  static_cast<long long>(c["missed_cycles"].get<int64_t>()),
                  static_cast<long long>(c["faults"].get<int64_t>()));
    o << buf;
  }
  o << "\nerrors: " << (s.errors.empty() ? "none" : std::to_string(s.errors.size())) << "\n";
  for (const auto& e : s.errors) o << "  - " << e << "\n";
  return o.str();
}

DumpCounts dump_log(const std::string& path, const lcmtypes::TypeRegistry& reg, const DumpFilter& filter,
                    std::ostream& out) {
  DumpCounts n;
  lcmtypes::LogReader reader(path);
  lcmtypes::DecodeOptions opt;
  opt.max_array = filter.max_array;
  int64_t first_ts = -1;
  // compared in whole microseconds, as the log stamps them (0.1 s is 100000 us, not 0.0999...)
  const double from_us = std::round(filter.from_s * 1e6), to_us = std::round(filter.to_s * 1e6);
  while (const lcm::LogEvent* ev = reader.next()) {
    if (first_ts < 0) first_ts = ev->timestamp;
    const auto since_us = static_cast<double>(ev->timestamp - first_ts);
    if (since_us > to_us) break;  // the stream is in time order
    if (since_us < from_us) continue;
    const double t_s = 1e-6 * since_us;
    if (!filter.channels.empty() &&
        std::find(filter.channels.begin(), filter.channels.end(), ev->channel) == filter.channels.end())
      continue;
    Json line;
    line["t_s"] = t_s;
    line["bus"] = reader.bus() == lcmtypes::Bus::kLab       ? "lab"
                  : reader.bus() == lcmtypes::Bus::kCameras ? "cameras"
                                                            : "robot";
    line["channel"] = ev->channel;
    try {
      const auto m = lcmtypes::decode_message(reg, ev->data, static_cast<size_t>(ev->datalen), opt);
      if (!m.type)
        throw lcmtypes::DecodeError("unknown type (fingerprint " + std::to_string(m.fingerprint) + ")");
      line["type"] = m.type->full_name();
      line["msg"] = m.value;
    } catch (const lcmtypes::DecodeError& e) {
      line["error"] = e.what();
      ++n.undecodable;
    }
    out << line.dump() << '\n';
    ++n.written;
  }
  return n;
}

}  // namespace juggler::tools

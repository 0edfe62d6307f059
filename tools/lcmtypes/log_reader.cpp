// LogReader: lcm-logger's event format read field by field, each length checked before it is used, so that a
// corrupt length (0x7fffffff, say) is damage to skip, not a huge allocation or a read past the end.
#include "tools/lcmtypes/log_reader.hpp"

#include <sys/stat.h>

#include <cstring>

#include "msgs/wire.hpp"

namespace juggler::lcmtypes {

namespace {
// sync word, event number, timestamp, channel length, data length (all big-endian)
constexpr int64_t kEventHeaderBytes = 4 + 8 + 8 + 4 + 4;
constexpr uint32_t kSyncWord = 0xEDA1DA01;
constexpr int32_t kMaxChannelBytes = 256;  // LCM allows 63; lcm-logger never writes more

using msgs::read_big_endian;
}  // namespace

LogFileReader::LogFileReader(const std::string& path) : path_(path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw LogError("cannot open log " + path + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw LogError("log " + path + " is not a regular file");
  file_size_ = st.st_size;
  if (file_size_ == 0) throw LogError("log " + path + " is empty (0 bytes)");
  open();
}

void LogFileReader::open() {
  file_.reset(std::fopen(path_.c_str(), "rb"));
  if (!file_) throw LogError("cannot open log " + path_ + ": " + std::strerror(errno));
  events_ = 0;
  good_end_ = 0;
  at_end_ = false;
  gaps_.clear();
}

void LogFileReader::rewind() { open(); }

int64_t LogFileReader::find_sync(int64_t from) {
  if (fseeko(file_.get(), from, SEEK_SET) != 0) return -1;
  uint32_t window = 0;
  int64_t pos = from;
  int c;
  while ((c = std::fgetc(file_.get())) != EOF) {
    window = (window << 8) | static_cast<uint32_t>(c);
    ++pos;
    if (pos - from >= 4 && window == kSyncWord) return pos - 4;
  }
  return -1;
}

bool LogFileReader::read_event_at(int64_t offset) {
  if (file_size_ - offset < kEventHeaderBytes) return false;
  if (fseeko(file_.get(), offset, SEEK_SET) != 0) return false;
  uint8_t h[kEventHeaderBytes];
  if (std::fread(h, 1, sizeof h, file_.get()) != sizeof h) return false;
  if (read_big_endian(h, 4) != kSyncWord) return false;
  const auto channel_len = static_cast<int32_t>(read_big_endian(h + 20, 4));
  const auto data_len = static_cast<int32_t>(read_big_endian(h + 24, 4));
  const int64_t left = file_size_ - offset - kEventHeaderBytes;
  if (channel_len <= 0 || channel_len > kMaxChannelBytes || data_len < 0 ||
      static_cast<int64_t>(channel_len) + data_len > left)
    return false;
  channel_.resize(static_cast<std::size_t>(channel_len));
  data_.resize(static_cast<std::size_t>(data_len));
  if (std::fread(channel_.data(), 1, channel_.size(), file_.get()) != channel_.size()) return false;
  if (data_len > 0 && std::fread(data_.data(), 1, data_.size(), file_.get()) != data_.size()) return false;
  event_.eventnum = static_cast<int64_t>(read_big_endian(h + 4, 8));
  event_.timestamp = static_cast<int64_t>(read_big_endian(h + 12, 8));
  event_.channel = channel_;
  event_.datalen = data_len;
  event_.data = data_.data();
  return true;
}

const lcm::LogEvent* LogFileReader::next() {
  while (!at_end_) {
    if (read_event_at(good_end_)) {
      good_end_ += kEventHeaderBytes + static_cast<int64_t>(event_.channel.size()) + event_.datalen;
      last_utime_ = event_.timestamp;
      ++events_;
      return &event_;
    }
    // Damage: resynchronise on the next sync word after the last good byte, or end there if there is none
    // (a truncated tail).
    const int64_t sync = good_end_ < file_size_ ? find_sync(good_end_ + 1) : -1;
    if (sync < 0) {
      at_end_ = true;
      break;
    }
    gaps_.push_back({good_end_, sync - good_end_});
    good_end_ = sync;
  }
  if (events_ == 0)
    throw LogUnreadable("damaged log " + path_ + ": it holds no readable LCM event (" +
                        std::to_string(file_size_) + " bytes; not an lcm-logger file?)");
  return nullptr;
}

std::string LogFileReader::damage_description() const {
  std::string out;
  if (truncated()) {
    out = "log " + path_ + " breaks at byte " + std::to_string(good_end_) + " of " +
          std::to_string(file_size_) + " (" + std::to_string(file_size_ - good_end_) +
          " unreadable bytes at the end) after " + std::to_string(events_) +
          " complete events, last at timestamp " + std::to_string(last_utime_) + " us";
  }
  for (const auto& g : gaps_) {
    if (!out.empty()) out += "; ";
    out += "skipped " + std::to_string(g.bytes) + " corrupt bytes at byte " + std::to_string(g.offset);
  }
  return out;
}

namespace {

// "<stem>.<what>.lcmlog" for "<stem>.lcmlog", else "<path>.<what>"
std::string beside_log(const std::string& robot_log, const std::string& what) {
  const std::string ext = ".lcmlog";
  if (robot_log.size() > ext.size() && robot_log.compare(robot_log.size() - ext.size(), ext.size(), ext) == 0)
    return robot_log.substr(0, robot_log.size() - ext.size()) + "." + what + ext;
  return robot_log + "." + what;
}

}  // namespace

std::string lab_log_path(const std::string& robot_log) { return beside_log(robot_log, "lab"); }

std::string camera_log_path(const std::string& robot_log) { return beside_log(robot_log, "cameras"); }

LogReader::LogReader(const std::string& path) {
  files_.emplace_back(path);
  buses_.push_back(Bus::kRobot);
  for (const auto& [beside, bus] :
       {std::pair{lab_log_path(path), Bus::kLab}, std::pair{camera_log_path(path), Bus::kCameras}}) {
    struct stat st {};
    if (stat(beside.c_str(), &st) == 0 && st.st_size > 0) {  // a quiet bus logs nothing
      files_.emplace_back(beside);
      buses_.push_back(bus);
    }
  }
}

void LogReader::rewind() {
  for (auto& f : files_) f.rewind();
  heads_.clear();
  last_ = -1;
  started_ = false;
}

const lcm::LogEvent* LogReader::next() {
  if (!started_) {
    started_ = true;
    for (auto& f : files_) heads_.push_back(f.next());
  } else if (last_ >= 0) {
    heads_[static_cast<std::size_t>(last_)] = files_[static_cast<std::size_t>(last_)].next();
  }
  last_ = -1;
  for (std::size_t i = 0; i < heads_.size(); ++i)
    if (heads_[i] && (last_ < 0 || heads_[i]->timestamp < heads_[static_cast<std::size_t>(last_)]->timestamp))
      last_ = static_cast<int>(i);
  return last_ < 0 ? nullptr : heads_[static_cast<std::size_t>(last_)];
}

int64_t LogReader::file_size() const {
  int64_t n = 0;
  for (const auto& f : files_) n += f.file_size();
  return n;
}

int64_t LogReader::events_read() const {
  int64_t n = 0;
  for (const auto& f : files_) n += f.events_read();
  return n;
}

int64_t LogReader::good_end() const {
  int64_t n = 0;
  for (const auto& f : files_) n += f.good_end();
  return n;
}

bool LogReader::truncated() const {
  for (const auto& f : files_)
    if (f.truncated()) return true;
  return false;
}

bool LogReader::at_end() const {
  for (const auto& f : files_)
    if (!f.at_end()) return false;
  return true;
}

bool LogReader::damaged() const {
  for (const auto& f : files_)
    if (f.damaged()) return true;
  return false;
}

std::string LogReader::damage_description() const {
  std::string out;
  for (const auto& f : files_) {
    const std::string d = f.damage_description();
    if (d.empty()) continue;
    if (!out.empty()) out += "; ";
    out += d;
  }
  return out;
}

}  // namespace juggler::lcmtypes

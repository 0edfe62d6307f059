// LogReader: lcm::LogFile plus file offsets, so truncation and skipped bytes are found and reported.
#include "log_reader.hpp"

#include <sys/stat.h>

#include <cstdio>
#include <cstring>

namespace juggler::lcmtypes {

namespace {
constexpr int64_t kEventHeaderBytes = 4 + 8 + 8 + 4 + 4;  // sync, event number, timestamp, two lengths
constexpr uint32_t kSyncWord = 0xEDA1DA01;
}

LogReader::LogReader(const std::string& path) : path_(path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw LogError("cannot open log " + path + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw LogError("log " + path + " is not a regular file");
  file_size_ = st.st_size;
  if (file_size_ == 0) throw LogError("log " + path + " is empty (0 bytes)");
  open();
}

void LogReader::open() {
  log_ = std::make_unique<lcm::LogFile>(path_, "r");
  if (!log_->good()) throw LogError("cannot open log " + path_);
  events_ = 0;
  good_end_ = 0;
  at_end_ = false;
  gaps_.clear();
}

void LogReader::rewind() { open(); }

int64_t LogReader::find_sync(int64_t from) const {
  std::FILE* f = std::fopen(path_.c_str(), "rb");
  if (!f) return -1;
  std::fseek(f, static_cast<long>(from), SEEK_SET);
  uint32_t window = 0;
  int64_t pos = from;
  int c;
  while ((c = std::fgetc(f)) != EOF) {
    window = (window << 8) | static_cast<uint32_t>(c);
    ++pos;
    if (pos - from >= 4 && window == kSyncWord) {
      std::fclose(f);
      return pos - 4;
    }
  }
  std::fclose(f);
  return -1;
}

const lcm::LogEvent* LogReader::next() {
  while (!at_end_) {
    const lcm::LogEvent* ev = log_->readNextEvent();
    if (ev) {
      const int64_t end = std::ftell(log_->getFilePtr());
      const int64_t expected = kEventHeaderBytes + static_cast<int64_t>(ev->channel.size()) + ev->datalen;
      if (end - good_end_ > expected) gaps_.push_back({good_end_, end - good_end_ - expected});
      good_end_ = end;
      last_utime_ = ev->timestamp;
      ++events_;
      return ev;
    }
    // lcm::LogFile stops at damage (and drops an event followed by a bad header): resynchronise on the
    // next sync word after the last good byte, or end there if there is none (a truncated tail).
    const int64_t sync = good_end_ < file_size_ ? find_sync(good_end_ + 1) : -1;
    if (sync < 0) {
      at_end_ = true;
      break;
    }
    gaps_.push_back({good_end_, sync - good_end_});
    good_end_ = sync;
    fseeko(log_->getFilePtr(), sync, SEEK_SET);
  }
  if (events_ == 0)
    throw LogError("log " + path_ + " holds no readable LCM event (" + std::to_string(file_size_) +
                   " bytes; not an lcm-logger file?)");
  return nullptr;
}

std::string LogReader::damage_description() const {
  std::string out;
  if (truncated()) {
    out = "log " + path_ + " breaks at byte " + std::to_string(good_end_) + " of " + std::to_string(file_size_) +
          " (" + std::to_string(file_size_ - good_end_) + " unreadable bytes at the end) after " +
          std::to_string(events_) + " complete events, last at timestamp " + std::to_string(last_utime_) + " us";
  }
  for (const auto& g : gaps_) {
    if (!out.empty()) out += "; ";
    out += "skipped " + std::to_string(g.bytes) + " corrupt bytes at byte " + std::to_string(g.offset);
  }
  return out;
}

}  // namespace juggler::lcmtypes

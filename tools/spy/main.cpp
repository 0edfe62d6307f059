// juggler-spy: an lcm-spy for the terminal. Every channel with its type (by fingerprint), count, rate,
// bandwidth and arrival jitter, refreshed in place; pick a channel (keys, or --channel) for its fields live.
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <iostream>
#include <sstream>

#include "tools/spy/spy.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

//! Puts the terminal in non-canonical, no-echo mode for single key presses; restores it on destruction.
class RawTerminal {
 public:
  RawTerminal() {
    if (!isatty(STDIN_FILENO) || tcgetattr(STDIN_FILENO, &old_) != 0) return;
    termios raw = old_;
    raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    active_ = tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
  }
  ~RawTerminal() {
    if (active_) tcsetattr(STDIN_FILENO, TCSANOW, &old_);
  }
  bool active() const { return active_; }

 private:
  termios old_{};
  bool active_ = false;
};

void terminal_size(int& rows, int& cols) {
  winsize ws{};
  rows = 40;
  cols = 120;
  if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_row > 0) {
    rows = ws.ws_row;
    cols = ws.ws_col;
  }
}

void draw(const juggler::tools::Spy& spy, const std::string& selected, bool show_fields, double now,
          double elapsed, const std::string& url) {
  int rows, cols;
  terminal_size(rows, cols);
  std::ostringstream out;
  out << "\x1b[H";  // home; each line clears its own tail, then clear below
  out << "juggler-spy  " << (url.empty() ? "default LCM URL" : url) << "  " << static_cast<int>(elapsed)
      << " s   keys: up/down or j/k select, enter fields, q quit\x1b[K\n";
  const auto lines = spy.table(now, cols - 2);
  int row = 1;
  int index = -1;
  for (const auto& l : lines) {
    const bool is_sel = index >= 0 && std::next(spy.channels().begin(), index)->first == selected;
    out << (is_sel ? "\x1b[7m>" : " ") << l << (is_sel ? "\x1b[0m" : "") << "\x1b[K\n";
    ++index;
    if (++row >= rows - 1) break;
  }
  if (show_fields && !selected.empty()) {
    out << "\x1b[K\n\x1b[1m" << selected << "\x1b[0m\x1b[K\n";
    row += 2;
    const auto value = spy.decode_last(selected, 16);
    const auto fields = value.is_null() ? std::vector<std::string>{"  (unknown type: no fields)"}
                                        : juggler::tools::field_lines(value);
    for (std::string l : fields) {
      if (row >= rows - 1) break;
      if (static_cast<int>(l.size()) > cols - 1) l.resize(static_cast<size_t>(cols - 1));
      out << l << "\x1b[K\n";
      ++row;
    }
  }
  out << "\x1b[J";
  std::cout << out.str() << std::flush;
}

//! Moves the selection by `step` channels (wrapping).
std::string move_selection(const juggler::tools::Spy& spy, const std::string& selected, int step) {
  const auto& ch = spy.channels();
  if (ch.empty()) return selected;
  std::vector<std::string> names;
  names.reserve(ch.size());
  for (const auto& kv : ch) names.push_back(kv.first);
  int i = 0;
  for (size_t k = 0; k < names.size(); ++k)
    if (names[k] == selected) i = static_cast<int>(k);
  const int n = static_cast<int>(names.size());
  if (selected.empty()) return names[0];
  return names[static_cast<size_t>(((i + step) % n + n) % n)];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "juggler-spy: every LCM channel with its type (by fingerprint), count, rate, bandwidth and arrival "
      "jitter,\n"
      "refreshed in place (ANSI; works over SSH). Select a channel to see its decoded fields live."};
  std::string channel, url, msgs_dir;
  bool once = false, json = false;
  double seconds = 2.0, refresh_s = 0.5;
  app.add_option("--channel", channel,
                 "show this channel's decoded fields live (or its last message with --once)");
  app.add_flag("--once", once, "listen for --seconds, print one snapshot and exit");
  app.add_option("--seconds", seconds, "listening time for --once [s]")->check(CLI::PositiveNumber);
  app.add_flag("--json", json, "with --once: print the snapshot as one JSON object");
  app.add_option("--refresh", refresh_s, "screen refresh period [s]")->check(CLI::PositiveNumber);
  app.add_option("--lcm-url", url, "LCM URL (default: $LCM_DEFAULT_URL or LCM's default)");
  app.add_option("--msgs-dir", msgs_dir,
                 "directory of .lcm type definitions (default: the types built into this program)");
  CLI11_PARSE(app, argc, argv);
  if (json && !once) {
    std::cerr << "juggler-spy: --json needs --once\n";
    return 2;
  }

  juggler::lcmtypes::TypeRegistry reg;
  try {
    reg = juggler::lcmtypes::load_project_types(msgs_dir);
  } catch (const std::exception& e) {
    std::cerr << "juggler-spy: " << e.what() << "\n";
    return 1;
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::cerr << "juggler-spy: cannot open LCM" << (url.empty() ? "" : " at " + url)
              << " (no multicast route? see FACTS.md: ip route add 224.0.0.0/4 dev lo)\n";
    return 1;
  }
  juggler::tools::Spy spy(lcm, reg);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  const double start = juggler::tools::now_seconds();
  if (once) {
    while (!g_stop && juggler::tools::now_seconds() - start < seconds) lcm.handleTimeout(20);
    const double now = juggler::tools::now_seconds();
    if (json) {
      auto snap = spy.snapshot(now, now - start);
      if (!channel.empty()) snap["last"] = spy.decode_last(channel, 64);
      std::cout << snap.dump() << std::endl;
    } else {
      for (const auto& l : spy.table(now, 0)) std::cout << l << "\n";
      if (!channel.empty()) {
        std::cout << "\n" << channel << "\n";
        for (const auto& l : juggler::tools::field_lines(spy.decode_last(channel, 16)))
          std::cout << l << "\n";
      }
    }
    return 0;
  }

  RawTerminal term;
  std::string selected = channel;
  bool show_fields = !channel.empty();
  std::cout << "\x1b[?25l\x1b[2J";  // hide cursor, clear
  double next_draw = start;
  while (!g_stop) {
    pollfd fds[2] = {{lcm.getFileno(), POLLIN, 0}, {STDIN_FILENO, POLLIN, 0}};
    const int nfds = term.active() ? 2 : 1;
    if (poll(fds, static_cast<nfds_t>(nfds), 20) > 0) {
      if (fds[0].revents & POLLIN) lcm.handle();
      if (nfds == 2 && (fds[1].revents & POLLIN)) {
        char keys[16];
        const ssize_t n = read(STDIN_FILENO, keys, sizeof keys);
        for (ssize_t i = 0; i < n; ++i) {
          const char k = keys[i];
          if (k == 'q') g_stop = 1;
          if (k == 'j' || (k == 'B' && i >= 2 && keys[i - 1] == '['))
            selected = move_selection(spy, selected, 1);
          if (k == 'k' || (k == 'A' && i >= 2 && keys[i - 1] == '['))
            selected = move_selection(spy, selected, -1);
          if (k == '\n' || k == '\r') show_fields = !show_fields;
        }
        next_draw = 0;
      }
    }
    const double now = juggler::tools::now_seconds();
    if (now >= next_draw) {
      if (selected.empty() && !spy.channels().empty()) selected = spy.channels().begin()->first;
      draw(spy, selected, show_fields, now, now - start, url);
      next_draw = now + refresh_s;
    }
  }
  std::cout << "\x1b[?25h" << std::endl;  // show cursor
  return 0;
}

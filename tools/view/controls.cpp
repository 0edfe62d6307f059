#include "tools/view/controls.hpp"

#include <cstdio>

namespace juggler::view {

bool press_key(Controls& c, int key, bool repeat) {
  for (const auto& k : toggle_keys())
    if (key == k.key) {
      if (!repeat) c.on.*(k.enabled) = !(c.on.*(k.enabled));
      return true;
    }
  switch (key) {
    case keys::kEscape:
    case 'Q':
      c.quit = true;
      return true;
    case keys::kSpace:
      if (!repeat) c.clock.paused = !c.clock.paused;
      return true;
    case keys::kRight:
      c.clock.step(c.step_s);
      return true;
    case keys::kUp:
    case keys::kEqual:
    case keys::kKpAdd:
      if (!repeat) c.clock.faster();
      return true;
    case keys::kDown:
    case keys::kMinus:
    case keys::kKpSubtract:
      if (!repeat) c.clock.slower();
      return true;
    case keys::kBackspace:
    case keys::kHome:
      c.restart = true;
      return true;
    case 'C':
      if (!repeat) c.cameras = !c.cameras;
      return true;
    default:
      return false;
  }
}

int drag_action(bool left, bool right, bool middle, bool shift) {
  if (right) return shift ? mjMOUSE_MOVE_H : mjMOUSE_MOVE_V;
  if (left) return shift ? mjMOUSE_ROTATE_H : mjMOUSE_ROTATE_V;
  if (middle) return mjMOUSE_ZOOM;
  return mjMOUSE_NONE;
}

void status_text(const ViewState& s, double t_s, const PlaybackClock* clock, std::string* keys,
                 std::string* values) {
  char t[64];
  std::snprintf(t, sizeof t, "%.3f s%s", t_s, clock && clock->paused ? "  (paused)" : "");
  char speed[32] = "live";
  if (clock) std::snprintf(speed, sizeof speed, "%gx", clock->speed);
  const BallSet& balls = s.drawn_balls();
  *keys = "time\nspeed\nballs\ncatches / drops\nplan";
  *values = (s.utime < 0 ? std::string("no IIWA_STATUS yet") : std::string(t)) + "\n" + speed + "\n" +
            std::to_string(balls.balls.size()) + " (" + (balls.source.empty() ? "none" : balls.source) +
            ")\n" + std::to_string(s.catches) + " / " + std::to_string(s.drops) + "\n" +
            (s.plan_id >= 0 ? std::to_string(s.plan_id) : std::string("none"));
  if (s.rejected > 0) {
    *keys += "\nrejected";
    *values += "\n" + std::to_string(s.rejected) + " (" + s.last_rejection.substr(0, 60) + ")";
  }
}

}  // namespace juggler::view

#include "tools/view/controls.hpp"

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

}  // namespace juggler::view

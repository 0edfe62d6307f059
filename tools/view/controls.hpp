// The viewer's keys and mouse as plain state changes (no GLFW): which key toggles, pauses, steps, changes the
// speed or starts over, and which MuJoCo camera motion a mouse drag is. Key codes are GLFW's (printable keys
// are their upper-case ASCII); juggler-view checks at compile time that the named ones match.
#pragma once

#include <mujoco/mujoco.h>

#include "tools/view/log_player.hpp"
#include "tools/view/overlays.hpp"

namespace juggler::view {

//! GLFW 3.3's codes of the keys the viewer uses besides letters.
namespace keys {
constexpr int kSpace = 32, kMinus = 45, kEqual = 61, kEscape = 256, kBackspace = 259, kRight = 262,
              kDown = 264, kUp = 265, kHome = 268, kKpSubtract = 333, kKpAdd = 334;
}  // namespace keys

//! What the keys change.
struct Controls {
  OverlayToggles on;
  PlaybackClock clock;
  bool cameras = false;  //!< the camera panel shown
  bool restart = false;  //!< start the log over (taken by the loop)
  bool quit = false;
  double step_s = 0.02;  //!< [s] of robot time per step
};

//! One key event: `repeat` for a held key (steps go on, toggles do not). True when the key means something.
bool press_key(Controls& c, int key, bool repeat);

//! MuJoCo's camera motion for a drag (mjMOUSE_*): left orbits, right pans, middle zooms; shift the
//! horizontal variants. mjMOUSE_NONE without a button.
int drag_action(bool left, bool right, bool middle, bool shift);

//! The status panel as two columns: time (and paused), speed (`clock`; none: live), the balls drawn and
//! their source, catches / drops, the plan in force, and the messages rejected when there are any. Before
//! the first IIWA_STATUS the time says so.
void status_text(const ViewState& s, double t_s, const PlaybackClock* clock, std::string* keys,
                 std::string* values);

}  // namespace juggler::view

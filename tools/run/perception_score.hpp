// BALL_STATE scored against BALL_TRUTH at the same utime, message by message as a log or a bus delivers
// them: the closed loop's figures (run summaries, tests). Truth comes every simulator period, a ball state
// per camera frame set; either may arrive first.
#pragma once

#include <cstdint>
#include <deque>
#include <juggler/ball_state_t.hpp>
#include <juggler/ball_truth_t.hpp>
#include <juggler/image_array_t.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <vector>

#include "daemon/perception/camera_model.hpp"

namespace juggler::run {

//! What the scorer found.
struct StateScore {
  long states = 0;                //!< BALL_STATE messages (source perception)
  long states_without_truth = 0;  //!< no BALL_TRUTH of the same utime (lost, or the log started/ended)
  std::int64_t first_utime = -1, last_utime = -1;  //!< [us] of the states scored
  // A ball in flight (or held) at a state's utime is matched to the nearest estimate within match_m.
  long flight_frames = 0, flight_matched = 0;
  double flight_pos_sq = 0, flight_vel_sq = 0, flight_pos_max = 0;  //!< [m^2], [m^2/s^2], [m] of the matched
  long held_frames = 0, held_matched = 0, held_flagged = 0;         //!< flagged: the estimate says held
  double held_pos_sq = 0, held_pos_max = 0;
  long id_changes = 0;  //!< a ball's matched estimate changed its track id (a restart or a swap)
  //! Estimates farther than spurious_m from every ball (and from where any ball was within the last 0.12 s:
  //! a ball the simulator moves leaves a coasting track behind), if seen from within spurious_range_m.
  long spurious = 0;
  std::vector<double> latency_ms;  //!< newest camera frame of a set logged -> its BALL_STATE logged (wall)

  double rate_hz() const;        //!< states per simulated second
  double flight_rms_mm() const;  //!< -1 when nothing matched
  double flight_vel_rms_mps() const;
  double held_rms_mm() const;
};

//! Scores as messages come.
class StateScorer {
 public:
  //! `cameras` (may be empty: every estimate is checked for being spurious) decide which estimates are
  //! seen from within `spurious_range_m`.
  explicit StateScorer(std::vector<perception::CameraModel> cameras = {}, double match_m = 0.05,
                       double spurious_m = 0.05, double spurious_range_m = 2.5);

  void add_truth(const juggler::ball_truth_t& t);
  //! `recv_us`: when it was received or logged (wall clock, for the latency), 0 if unknown.
  void add_state(const juggler::ball_state_t& s, std::int64_t recv_us = 0);
  //! A camera frame of `utime` received or logged at `recv_us` (for the latency).
  void add_frame(std::int64_t utime, std::int64_t recv_us);
  //! Scores what is still waiting for its truth and returns the figures.
  const StateScore& finish();
  const StateScore& score() const { return score_; }

 private:
  void evaluate(const juggler::ball_state_t& s);
  std::vector<perception::CameraModel> cams_;
  double match_m_, spurious_m_, range_m_;
  std::deque<juggler::ball_truth_t> truth_;  // the last second
  std::deque<juggler::ball_state_t> pending_;
  std::map<std::int64_t, std::int64_t> frame_recv_us_, state_recv_us_;  // utime -> newest receipt
  std::map<int, int> last_id_;  // truth ball -> track id it was last matched to
  StateScore score_;
};

//! The camera models of configs/perception.yaml (config_dir()); empty if it cannot be read.
std::vector<perception::CameraModel> configured_cameras();

//! The perception section of a run summary.
nlohmann::json to_json(const StateScore& s);

//! The capture utime of an encoded CAMERA_<name> image array, from its header alone (the images are not
//! decoded); false if the bytes are not an image_array_t.
bool image_array_utime(const void* data, int size, std::int64_t& utime);

}  // namespace juggler::run

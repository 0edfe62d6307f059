// LCM <-> perception: camera image arrays in, BALL_STATE and PERCEPTION_STATUS out. The only perception
// code that includes generated message headers (besides main.cpp).
#pragma once

#include <juggler/ball_state_t.hpp>
#include <juggler/image_array_t.hpp>
#include <juggler/perception_status_t.hpp>
#include <string>

#include "daemon/perception/camera_model.hpp"
#include "daemon/perception/frame_set.hpp"
#include "daemon/perception/tracker.hpp"

namespace juggler::perception {

//! Decodes one CAMERA_<name> image array for camera `index` of model `cam`: depth (UINT16 mm or FLOAT32 m),
//! label (INT16) and RGB (UINT8) if present. Returns false with `error` naming what was wrong (empty,
//! truncated, wrong size or type, mismatched headers); never throws on bad content.
bool decode_image_array(const juggler::image_array_t& msg, int index, const CameraModel& cam,
                        DecodedFrame& out, std::string& error);

//! BALL_STATE of the confirmed tracks (source "perception").
juggler::ball_state_t to_ball_state(const BallTracker& tracker, std::int64_t utime);

//! Summary of latencies [ms] for the status.
struct LatencyStats {
  double p50_ms = 0, p99_ms = 0;
};

//! PERCEPTION_STATUS from the cameras' health.
juggler::perception_status_t to_status(const std::vector<CameraModel>& cams, const FrameSetAssembler& frames,
                                       std::int64_t utime, int num_tracks, const LatencyStats& latency,
                                       const std::string& message);

}  // namespace juggler::perception

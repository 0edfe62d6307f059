// Packs rendered camera images into Drake-compatible image arrays (juggler::image_array_t).
#pragma once

#include <juggler/image_array_t.hpp>

#include "sim/cameras/camera_rig.hpp"

namespace juggler::sim {

//! One image array per camera: depth (DEPTH, UINT16 mm or FLOAT32 m), label (LABEL, INT16), [rgb (RGB,
//! UINT8)]. Every header carries `seq`, the render's `utime` and the camera name as frame_name.
juggler::image_array_t to_image_array(const CameraImages& img, std::int32_t seq);

//! Channel name of a camera: "CAMERA_<name>".
inline std::string camera_channel(const std::string& name) { return "CAMERA_" + name; }

}  // namespace juggler::sim

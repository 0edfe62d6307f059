#include "daemon/perception/translate.hpp"

#include <cmath>
#include <cstring>

namespace juggler::perception {

namespace {

using juggler::image_t;

int bytes_per_channel(std::int8_t t) {
  switch (t) {
    case image_t::CHANNEL_TYPE_INT8:
    case image_t::CHANNEL_TYPE_UINT8:
      return 1;
    case image_t::CHANNEL_TYPE_INT16:
    case image_t::CHANNEL_TYPE_UINT16:
      return 2;
    case image_t::CHANNEL_TYPE_INT32:
    case image_t::CHANNEL_TYPE_UINT32:
    case image_t::CHANNEL_TYPE_FLOAT32:
      return 4;
    case image_t::CHANNEL_TYPE_FLOAT64:
      return 8;
    default:
      return 0;
  }
}

bool check_layout(const image_t& im, const CameraModel& cam, int channels, std::string& error) {
  const int bpc = bytes_per_channel(im.channel_type);
  const std::string what = "image " + std::to_string(im.pixel_format) + ": ";
  if (bpc == 0) return error = what + "unknown channel type " + std::to_string(im.channel_type), false;
  if (im.width != cam.width || im.height != cam.height)
    return error = what + std::to_string(im.width) + "x" + std::to_string(im.height) + " but camera '" +
                   cam.name + "' is " + std::to_string(cam.width) + "x" + std::to_string(cam.height),
           false;
  if (im.compression_method != image_t::COMPRESSION_METHOD_NOT_COMPRESSED)
    return error = what + "compressed images are not supported", false;
  if (im.bigendian) return error = what + "big-endian data is not supported", false;
  const std::int64_t row = static_cast<std::int64_t>(im.width) * channels * bpc;
  if (im.row_stride < row)
    return error = what + "row_stride " + std::to_string(im.row_stride) + " < " + std::to_string(row), false;
  const std::int64_t need = static_cast<std::int64_t>(im.row_stride) * (im.height - 1) + row;
  if (im.size != static_cast<std::int64_t>(im.data.size()) || im.size < need)
    return error =
               what + "truncated: " + std::to_string(im.data.size()) + " bytes, need " + std::to_string(need),
           false;
  return true;
}

template <typename T>
cv::Mat wrap(const image_t& im, int cv_type) {
  return cv::Mat(im.height, im.width, cv_type, const_cast<std::uint8_t*>(im.data.data()), im.row_stride);
}

}  // namespace

bool decode_image_array(const juggler::image_array_t& msg, int index, const CameraModel& cam,
                        DecodedFrame& out, std::string& error) {
  out = DecodedFrame{};
  out.camera = index;
  out.utime = msg.header.utime;
  if (msg.num_images <= 0 || msg.images.empty()) return error = "empty image array", false;
  if (msg.num_images != static_cast<int>(msg.images.size())) return error = "num_images mismatch", false;
  if (!msg.header.frame_name.empty() && msg.header.frame_name != cam.name)
    return error = "frame_name '" + msg.header.frame_name + "' on the channel of camera '" + cam.name + "'",
           false;
  for (const auto& im : msg.images) {
    if (im.header.utime != msg.header.utime) return error = "images of different utimes in one array", false;
    if (im.pixel_format == image_t::PIXEL_FORMAT_DEPTH) {
      if (!check_layout(im, cam, 1, error)) return false;
      if (im.channel_type == image_t::CHANNEL_TYPE_UINT16) {
        wrap<std::uint16_t>(im, CV_16UC1).convertTo(out.depth_m, CV_32FC1, 1e-3);
      } else if (im.channel_type == image_t::CHANNEL_TYPE_FLOAT32) {
        out.depth_m = wrap<float>(im, CV_32FC1).clone();
        cv::patchNaNs(out.depth_m, 0);             // NaN -> missing
        out.depth_m.setTo(0, out.depth_m > 1e3f);  // inf -> missing
      } else {
        return error =
                   "depth channel type " + std::to_string(im.channel_type) + " (want UINT16 mm or FLOAT32 m)",
               false;
      }
    } else if (im.pixel_format == image_t::PIXEL_FORMAT_LABEL) {
      if (im.channel_type != image_t::CHANNEL_TYPE_INT16)
        return error = "label channel type must be INT16", false;
      if (!check_layout(im, cam, 1, error)) return false;
      out.label = wrap<std::int16_t>(im, CV_16SC1).clone();
    } else if (im.pixel_format == image_t::PIXEL_FORMAT_RGB) {
      if (im.channel_type != image_t::CHANNEL_TYPE_UINT8)
        return error = "rgb channel type must be UINT8", false;
      if (!check_layout(im, cam, 3, error)) return false;
      out.rgb = wrap<std::uint8_t>(im, CV_8UC3).clone();
    }  // other formats are ignored
  }
  if (out.depth_m.empty()) return error = "no depth image", false;
  return true;
}

juggler::ball_state_t to_ball_state(const BallTracker& tracker, std::int64_t utime) {
  juggler::ball_state_t m;
  m.utime = utime;
  m.source = "perception";
  for (const auto& t : tracker.tracks()) {
    if (!tracker.params().publishable(t, utime)) continue;
    m.id.push_back(t.id);
    std::vector<double> p(3), v(3), c(36);
    for (int k = 0; k < 3; ++k) {
      p[k] = t.x[k];
      v[k] = t.x[3 + k];
    }
    for (int r = 0; r < 6; ++r)
      for (int col = 0; col < 6; ++col) c[6 * r + col] = t.P(r, col);
    m.position.push_back(p);
    m.velocity.push_back(v);
    m.covariance.push_back(c);
    m.quality.push_back(t.quality(tracker.params().quality_window));
    m.held.push_back(t.held);
  }
  m.num_balls = static_cast<std::int32_t>(m.id.size());
  return m;
}

juggler::perception_status_t to_status(const std::vector<CameraModel>& cams, const FrameSetAssembler& frames,
                                       std::int64_t utime, int num_tracks, const LatencyStats& latency,
                                       const std::string& message) {
  juggler::perception_status_t s;
  s.utime = utime;
  s.num_cameras = static_cast<std::int32_t>(cams.size());
  for (int i = 0; i < s.num_cameras; ++i) {
    s.camera.push_back(cams[i].name);
    s.camera_ok.push_back(frames.camera_ok(i, utime));
    s.frames.push_back(frames.health()[i].frames);
  }
  s.frames_rejected = frames.rejected_total();
  s.num_tracks = num_tracks;
  s.latency_ms_p50 = latency.p50_ms;
  s.latency_ms_p99 = latency.p99_ms;
  s.last_message = message;
  return s;
}

}  // namespace juggler::perception

#include "sim/cameras/image_translate.hpp"

#include <cstring>

namespace juggler::sim {

namespace {

template <typename T>
juggler::image_t make_image(const juggler::header_t& hdr, int w, int h, const std::vector<T>& px,
                            int channels, std::int8_t pixel_format, std::int8_t channel_type) {
  juggler::image_t im;
  im.header = hdr;
  im.width = w;
  im.height = h;
  im.row_stride = static_cast<std::int32_t>(w * channels * sizeof(T));
  im.size = static_cast<std::int32_t>(px.size() * sizeof(T));
  im.data.resize(im.size);
  std::memcpy(im.data.data(), px.data(), im.size);
  im.bigendian = false;
  im.pixel_format = pixel_format;
  im.channel_type = channel_type;
  im.compression_method = juggler::image_t::COMPRESSION_METHOD_NOT_COMPRESSED;
  return im;
}

}  // namespace

juggler::image_array_t to_image_array(const CameraImages& img, std::int32_t seq) {
  juggler::image_array_t arr;
  arr.header.seq = seq;
  arr.header.utime = img.utime;
  arr.header.frame_name = img.name;
  const int w = img.width, h = img.height;
  if (img.depth_format == DepthFormat::kUint16Mm)
    arr.images.push_back(make_image(arr.header, w, h, img.depth_mm, 1, juggler::image_t::PIXEL_FORMAT_DEPTH,
                                    juggler::image_t::CHANNEL_TYPE_UINT16));
  else
    arr.images.push_back(make_image(arr.header, w, h, img.depth_m, 1, juggler::image_t::PIXEL_FORMAT_DEPTH,
                                    juggler::image_t::CHANNEL_TYPE_FLOAT32));
  arr.images.push_back(make_image(arr.header, w, h, img.label, 1, juggler::image_t::PIXEL_FORMAT_LABEL,
                                  juggler::image_t::CHANNEL_TYPE_INT16));
  if (!img.rgb.empty())
    arr.images.push_back(make_image(arr.header, w, h, img.rgb, 3, juggler::image_t::PIXEL_FORMAT_RGB,
                                    juggler::image_t::CHANNEL_TYPE_UINT8));
  arr.num_images = static_cast<std::int32_t>(arr.images.size());
  return arr;
}

}  // namespace juggler::sim

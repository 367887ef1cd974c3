#pragma once
// Private to core: what a BvhDevice holds (the one place an RTCDevice is made and released).

#include <embree3/rtcore.h>

#include "core/bvh.h"

namespace sketchbone {

struct BvhDevice::Impl {
  RTCDevice device = nullptr;
  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (device) rtcReleaseDevice(device);
  }
};

}  // namespace sketchbone

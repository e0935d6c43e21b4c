#pragma once
// Process-wide Embree device. Errors reported by Embree are logged to stderr and remembered, so
// that scene building can fail with the message instead of rendering a broken scene.
#include <embree3/rtcore.h>

#include <string>

namespace mist {

/// The shared device (created on first use, lives until exit).
RTCDevice embree_device();

/// Throws std::runtime_error naming `what` if Embree reported an error since the last call.
void throw_on_embree_error(const char* what);

}  // namespace mist

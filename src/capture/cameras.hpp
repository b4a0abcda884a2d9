// The camera implementations' factories, each in its own file (camera.cpp dispatches).
#pragma once

#include <memory>
#include <string>

#include "pantilt/capture/camera.hpp"

namespace pantilt::capture {

/// "PRESET" or "PRESET:SEED".
OpenedCamera open_sim_camera(const std::string& spec, const CameraOptions& options);

/// `uri` empty: the first device. Throws InputError when built without OpenNI2.
std::unique_ptr<Camera> open_openni2_camera(const std::string& uri, const CameraOptions& options);

}  // namespace pantilt::capture

/// @file pantilt.hpp
/// Everything pantilt::pantilt offers: the kinematics core and the file formats.
#pragma once

#include "pantilt/core.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/io/calibration_file.hpp"

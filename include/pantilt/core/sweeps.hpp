/// @file sweeps.hpp
/// Which recorded frames of a calibration sweep are which, from their commanded pulses alone
/// (the counterpart of sweep_plan.hpp, which makes them): the rest frame, the first frame with
/// both rest pulses, defines the world; the pan sweep holds the frames with tilt at its rest
/// pulse and pan moved; the tilt sweep those with pan at rest and tilt moved; the mixed frames
/// moved both. A later return to both rest pulses belongs to none of them.
///
/// Every module that asks "which frame is the world?" asks this: the dataset reader, the
/// calibrator's checks, the report and the targeting experiment.
#pragma once

#include <cstddef>
#include <vector>

namespace pantilt {

struct SweepSplit {
  int rest = -1;           ///< index of the rest frame, or -1 when no frame has both rest pulses
  std::vector<int> pan;    ///< tilt at its rest pulse, pan moved
  std::vector<int> tilt;   ///< pan at its rest pulse, tilt moved
  std::vector<int> mixed;  ///< both moved
};

/// Splits `frames` (anything with pan_us and tilt_us, in capture order) by their pulses;
/// indices into `frames`.
template <typename Frame>
SweepSplit split_sweeps(const std::vector<Frame>& frames, double pan_rest_us, double tilt_rest_us) {
  SweepSplit split;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const bool pan_rest = frames[k].pan_us == pan_rest_us;
    const bool tilt_rest = frames[k].tilt_us == tilt_rest_us;
    if (pan_rest && tilt_rest) {
      if (split.rest < 0) split.rest = int(k);
      continue;
    }
    (tilt_rest ? split.pan : pan_rest ? split.tilt : split.mixed).push_back(int(k));
  }
  return split;
}

}  // namespace pantilt

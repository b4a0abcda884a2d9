/// @file diagnostics.hpp
/// What a calibration found that its user should hear of, as data (Result::diagnostics): a code,
/// what it concerns and its numbers. calib states the finding (describe()); what to do about it
/// is said by the interface the user meets, naming its own options (pipeline/diagnostics.hpp:
/// pt_calibrate's flags, the Python module's keywords).
#pragma once

#include <string>

namespace pantilt::calib {

enum class Servo { pan, tilt };
const char* to_string(Servo servo);  ///< "pan", "tilt"

/// What a fit's residuals are of.
enum class Measured { corners_3d, pixels, pixels_and_depths };

struct Diagnostic {
  enum class Code {
    /// The residuals miss the model by `ratio` times their noise model (the RMS of the whitened
    /// residuals), far beyond what noise explains.
    misfit,
    /// `count` of `of` frames have over a quarter of their corners far off the model against
    /// the residuals' own robust scale: a systematic misfit, not noise.
    misfit_frames,
    /// Frame `frame`'s pulse `pulse_us` for `servo` disagrees with the turn its corners show:
    /// `miss_rad` off the map the other `count` moves give, `ratio` times their scatter. The
    /// move is left out of the servo's map (it still fits the axes).
    move_off_map,
    /// The servo's map still misses a move by over `ratio` times the others' scatter after
    /// `count` were left out: the servo does not follow one map over these pulses.
    map_still_off,
    /// The bundle fit did not converge with the camera held (`detail`: the solver's words),
    /// so the result is the rigid fit's (3D corners).
    held_camera_did_not_converge,
  };
  Code code = Code::misfit;
  Servo servo = Servo::pan;
  /// misfit, misfit_frames: what was fitted, and whether the camera was held (its intrinsics
  /// are then a suspect) or refined.
  Measured measured = Measured::corners_3d;
  bool camera_held = true;
  int frame = 0;
  double pulse_us = 0.0;
  double miss_rad = 0.0;
  double ratio = 0.0;
  int count = 0;
  int of = 0;
  std::string detail;
};

/// The finding in words, what was found and where, without what to do about it in any one
/// interface's terms.
std::string describe(const Diagnostic& diagnostic);

}  // namespace pantilt::calib

/// @file diagnostics.hpp
/// What a calibration found that its user should hear of, as data (Result::diagnostics): a code,
/// what it concerns and its numbers. calib states the finding (describe()); what to do about it
/// is said by the interface the user meets, naming its own options (pipeline/diagnostics.hpp:
/// pt_calibrate's flags, the Python module's keywords).
#pragma once

#include <string>
#include <vector>

namespace pantilt::calib {

enum class Servo { pan, tilt };
const char* to_string(Servo servo);  ///< "pan", "tilt"

/// What a fit's residuals are of.
enum class Measured { corners_3d, pixels, pixels_and_depths };

/// A quantity the fit held at its given value, which a misfit may be due to (HeldTest).
enum class HeldQuantity {
  focal_length,           ///< fx and fy together (their ratio held)
  principal_point,        ///< cx, cy
  radial_distortion,      ///< k1, k2
  tangential_distortion,  ///< p1, p2
  k3,
  square_size,            ///< the board's square (rig.yaml's board.square_m)
  /// A servo's rest pulse (rig.yaml's rest_us, where the rest frame was taken): the pulse its
  /// map turns from, which every move's angle is measured against.
  rest_pulse,
};
const char* to_string(HeldQuantity quantity);  ///< "focal length", "principal point", ...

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
    /// The bundle fit with the camera held stopped after `count` iterations without converging
    /// (the result is where it stopped), or failed (`detail`: the solver's words; the result is
    /// the rigid fit's).
    held_camera_did_not_converge,
    /// The noise the fit learned, `learned` px, is `ratio` times what the images' own noise
    /// predicts for the corners, `predicted` px, and beyond what a detector's systematic error
    /// adds: the residuals are a misfit, not noise.
    noise_beyond_images,
    /// `quantity`, held at `given`, explains `ratio` of the residuals' sum of squares: freed, it
    /// would move to `suggested` (1-sigma `sigma`, each of its parameters). `detail`, when not
    /// empty, is what else says so (the squares as the depth images measure them). A rest
    /// pulse: `servo`'s, `ratio` of its map's residuals, `miss_rad` the angle every move is off
    /// the map through the rest pulse by.
    held_quantity_off,
    /// The pan axis lies `suggested[0]` deg from the camera's y axis and the tilt axis
    /// `suggested[1]` deg from its x axis, both over 45: a camera mounted on its side, or the
    /// servos' channels swapped (the pan pulses turning the servo that carries the camera).
    /// The model takes the pan servo to carry the tilt one; `count` diagonal poses (both servos
    /// off rest) test that, none without them.
    axes_crossed,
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
  /// noise_beyond_images: the learned and the predicted pixel noise (px).
  double learned = 0.0;
  double predicted = 0.0;
  /// held_quantity_off: which, its given values and those the data suggest, with their sigmas
  /// (focal length: fx, fy; principal point: cx, cy; radial: k1, k2; tangential: p1, p2; k3;
  /// square: m).
  HeldQuantity quantity = HeldQuantity::focal_length;
  std::vector<double> given;
  std::vector<double> suggested;
  std::vector<double> sigma;
};

/// The finding in words, what was found and where, without what to do about it in any one
/// interface's terms.
std::string describe(const Diagnostic& diagnostic);

}  // namespace pantilt::calib

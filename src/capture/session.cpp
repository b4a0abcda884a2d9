// run_session(): the live calibration sweep (see session.hpp).
#include "pantilt/capture/session.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <tuple>

#include "pantilt/calib/input.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/vision/board_detection.hpp"

namespace pantilt::capture {
namespace {

namespace fs = std::filesystem;

/// Whether `name` is one of a dataset's files (or an atomic write's leftover of one:
/// NAME.tmp-PID-N) in `folder` ("" for the dataset's own folder, "color" or "depth").
bool dataset_file(const std::string& folder, const std::string& name) {
  const std::string base = name.substr(0, name.find(".tmp-"));
  if (folder.empty()) {
    return base == "rig.yaml" || base == "frames.csv" || base == "corners.csv" || base == "truth.yaml";
  }
  return base.size() > 10 && base.rfind("frame_", 0) == 0 && base.compare(base.size() - 4, 4, ".png") == 0 &&
         base.find_first_not_of("0123456789", 6) == base.size() - 4;
}

/// The first file or folder in `dataset` that is not a dataset's, if any.
std::optional<fs::path> foreign_file(const fs::path& dataset) {
  for (const fs::directory_entry& entry : fs::directory_iterator(dataset)) {
    const std::string name = entry.path().filename().string();
    if ((name == "color" || name == "depth") && entry.is_directory() && !entry.is_symlink()) {
      for (const fs::directory_entry& image : fs::directory_iterator(entry.path())) {
        if (!image.is_regular_file() || !dataset_file(name, image.path().filename().string())) return image.path();
      }
    } else if (!entry.is_regular_file() || !dataset_file("", name)) {
      return entry.path();
    }
  }
  return std::nullopt;
}

void write_png(const fs::path& path, const cv::Mat& image) {
  std::vector<uchar> png;
  if (!cv::imencode(".png", image, png, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
    throw FileError(path.string() + ": cannot encode the image as PNG");
  }
  io::write_file_atomically(path, std::string(png.begin(), png.end()));
}

std::string pulses_text(double pan_us, double tilt_us) {
  char text[64];
  std::snprintf(text, sizeof text, "pan %.1f us, tilt %.1f us", pan_us, tilt_us);
  return text;
}

/// A further station's pan range: from `edge` (the furthest pan pulse seen so far on this
/// side), in steps of the nominal search step, inward while the board stays in view (how much
/// travel it shares with the stations before), then outward until it leaves the view or the
/// board's limits. Throws InputError when the board is not in view at `edge`.
template <typename MoveAndSettle, typename Log>
SweepRange find_station_range(Camera& camera, const io::DatasetRig& rig,
                              const SessionOptions& options, const device::ServoLimits& limits, double edge, bool right,
                              const MoveAndSettle& move_and_settle, const Log& log) {
  const double tilt_rest = quantise_pulse_us(rig.tilt_servo.rest_us());
  const double step_us = quantise_pulse_us(deg_to_rad(options.station_search_step_deg) / rig.pan_servo.gain_rad_per_us());
  const double outward = right ? 1.0 : -1.0;
  const auto seen_at = [&](double pan_us) {
    move_and_settle(pan_us, tilt_rest);
    const vision::BoardDetection found = vision::detect_board(camera.look().color, rig.board.cols, rig.board.rows);
    log("  looking at " + pulses_text(pan_us, tilt_rest) + ": " + (found.found ? "board found" : "no board"));
    return found.found;
  };
  const auto inside = [&](double pan_us) { return pan_us >= limits.pan_min_us && pan_us <= limits.pan_max_us; };
  if (!seen_at(edge)) {
    char message[320];
    std::snprintf(message, sizeof message,
                  "the board is not in view at pan %.1f us, where the stations before reach: place it so that the "
                  "camera sees all of it there (neighbouring stations must share about 10 deg of travel), and start again",
                  edge);
    throw InputError(message);
  }
  double inner = edge;
  while (inside(inner - outward * step_us) && seen_at(inner - outward * step_us)) inner -= outward * step_us;
  double outer = edge;
  while (inside(outer + outward * step_us) && seen_at(outer + outward * step_us)) outer += outward * step_us;
  return {std::min(inner, outer), std::max(inner, outer), options.pan_frames};
}

}  // namespace

SweepRange automatic_range(const io::DatasetRig& rig, const std::vector<Eigen::Vector2d>& corners, bool pan,
                           double fraction, double min_us, double max_us, int frames) {
  const int cols = rig.board.cols;
  const int rows = rig.board.rows;
  const PinholeCamera& camera = rig.camera;
  const auto at = [&](int r, int c) { return corners[std::size_t(r * cols + c)]; };
  // The board's outer corners pushed out by one and a half squares along both grid directions:
  // the outer squares and half a square of white margin, which a detector needs to see.
  double low = HUGE_VAL;
  double high = -HUGE_VAL;
  const auto angle_of = [&](const Eigen::Vector2d& pixel) {
    const Eigen::Vector3d ray = camera.ray(pixel);
    return pan ? std::atan2(ray.x(), ray.z()) : std::atan2(ray.y(), ray.z());
  };
  for (const int r : {0, rows - 1}) {
    for (const int c : {0, cols - 1}) {
      const Eigen::Vector2d p = at(r, c);
      const Eigen::Vector2d out = (p - at(r == 0 ? 1 : rows - 2, c)) + (p - at(r, c == 0 ? 1 : cols - 2));
      const double a = angle_of(p + 1.5 * out);
      low = std::min(low, a);
      high = std::max(high, a);
    }
  }
  const double inset_x = 0.02 * camera.width;
  const double inset_y = 0.02 * camera.height;
  const double edge_low = angle_of(pan ? Eigen::Vector2d(inset_x, camera.cy) : Eigen::Vector2d(camera.cx, inset_y));
  const double edge_high = angle_of(pan ? Eigen::Vector2d(camera.width - 1 - inset_x, camera.cy)
                                        : Eigen::Vector2d(camera.cx, camera.height - 1 - inset_y));
  // Which way a larger pulse turns the view is not known before the calibration: the same
  // turn both ways.
  const double turn_rad = std::min(low - edge_low, edge_high - high);
  if (!(turn_rad > 0.0)) {
    throw InputError(std::string("at the rest pose the board reaches the image's ") +
                     (pan ? "left or right" : "top or bottom") +
                     " edge: place it nearer the middle of the view, so that the rig can turn both ways with it in view");
  }
  const ServoMap& nominal = pan ? rig.pan_servo : rig.tilt_servo;
  const double gain = nominal.gain_rad_per_us();
  const double rest = nominal.rest_us();
  const double half_us = fraction * turn_rad / gain;
  return {quantise_pulse_us(std::max(min_us, rest - half_us)), quantise_pulse_us(std::min(max_us, rest + half_us)), frames};
}

void check_session(const fs::path& dataset, const SessionOptions& options) {
  if (options.pan_frames < calib::kMinSweepFrames || options.tilt_frames < calib::kMinSweepFrames ||
      options.pan_frames > 1000 || options.tilt_frames > 1000) {
    throw InputError("--pan-frames and --tilt-frames must be " + std::to_string(calib::kMinSweepFrames) +
                     "..1000: the calibration needs that many a sweep");
  }
  if (options.mixed.frames < 0 || options.mixed.frames > 1000) throw InputError("--mixed-frames must be 0..1000");
  if (options.stations < 1 || options.stations > 9) throw InputError("--stations must be 1..9");
  if (options.placements < 0 || options.placements > int(standard_placements().size())) {
    throw InputError("--placements must be 0.." + std::to_string(standard_placements().size()));
  }
  if (!(options.station_search_step_deg > 0.0)) throw InputError("the station search step must be positive");
  if (!(options.mixed.fraction > 0.0 && options.mixed.fraction <= 1.0)) {
    throw InputError("the diagonal poses' fraction of the ranges must be in (0, 1]");
  }
  if (!(options.settle_s >= 0.0)) throw InputError("--settle must be at least 0 s");
  // An axis's covariance, taken over the frames that move its servo (each station's sweep and
  // diagonal poses), needs 2 frames more than the line's 4 degrees of freedom.
  constexpr int kMovedFrames = 6;
  const int sweeps = options.stations + options.placements;
  for (const auto& [frames, name] : {std::pair{options.pan_frames, "pan"}, std::pair{options.tilt_frames, "tilt"}}) {
    if ((frames + options.mixed.frames) * sweeps < kMovedFrames) {
      throw InputError("the session would move " + std::string(name) + " in " + std::to_string((frames + options.mixed.frames) * sweeps) +
                       " frames; its axis's covariance needs at least " + std::to_string(kMovedFrames) +
                       " (2 more than the axis's 4 degrees of freedom): more --" + name + "-frames or --mixed-frames");
    }
  }
  const bool empty = !fs::exists(dataset) || (fs::is_directory(dataset) && fs::is_empty(dataset));
  if (empty) return;
  switch (options.existing) {
    case ExistingDataset::refuse:
      throw FileError(dataset.string() + ": exists and is not an empty directory; choose a new --save-dataset, or "
                      "--overwrite to replace the dataset in it, or --resume to continue the session that wrote it");
    case ExistingDataset::overwrite:
      if (!fs::is_directory(dataset)) throw FileError(dataset.string() + ": --overwrite: not a directory; nothing replaced");
      if (const std::optional<fs::path> foreign = foreign_file(dataset)) {
        throw FileError(dataset.string() + ": --overwrite replaces a dataset, and " + foreign->string() +
                        " is not a dataset's file: nothing replaced (choose another --save-dataset)");
      }
      return;
    case ExistingDataset::resume:
      for (const char* name : {"rig.yaml", "frames.csv"}) {
        if (!fs::is_regular_file(dataset / name)) {
          throw FileError(dataset.string() + ": --resume continues a session's dataset, and it has no " + name +
                          " (give --overwrite to start again in it, or a new --save-dataset)");
        }
      }
      return;
  }
}

SessionResult run_session(device::ServoLink& link, Camera& camera, const io::DatasetRig& rig, const fs::path& dataset,
                          const SessionOptions& options) {
  check_session(dataset, options);
  const auto log = [&](const std::string& line) {
    if (options.log) options.log(line);
  };
  const bool depth = camera.has_depth();
  const device::ServoLimits limits = link.limits();
  const auto check_range = [](const std::pair<double, double>& range, double min_us, double max_us, const char* option) {
    if (!(range.first < range.second) || range.first < min_us || range.second > max_us) {
      char message[160];
      std::snprintf(message, sizeof message, "%s %.1f,%.1f must rise and lie within the board's limits [%.1f, %.1f] us",
                    option, range.first, range.second, min_us, max_us);
      throw InputError(message);
    }
  };
  if (options.pan_range_us) check_range(*options.pan_range_us, limits.pan_min_us, limits.pan_max_us, "--pan-range");
  if (options.tilt_range_us) check_range(*options.tilt_range_us, limits.tilt_min_us, limits.tilt_max_us, "--tilt-range");
  // What the board's limits allow, before the first move: the rest pose inside them, and a
  // sweep as wide as the calibration needs (kMinSweepSpan_deg of nominal angle).
  for (const auto& [name, servo, low_us, high_us, given] :
       {std::tuple{"pan", &rig.pan_servo, limits.pan_min_us, limits.pan_max_us, &options.pan_range_us},
        std::tuple{"tilt", &rig.tilt_servo, limits.tilt_min_us, limits.tilt_max_us, &options.tilt_range_us}}) {
    char message[320];
    const double rest_us = quantise_pulse_us(servo->rest_us());
    if (!(rest_us >= low_us && rest_us <= high_us)) {
      std::snprintf(message, sizeof message,
                    "the %s rest pulse %.1f us lies outside the board's limits %.1f..%.1f us: set the board's limits "
                    "(docs/protocol.md) or the rest pulse (rig.yaml) so that they hold it",
                    name, rest_us, low_us, high_us);
      throw InputError(message);
    }
    const double span_us = *given ? (*given)->second - (*given)->first : high_us - low_us;
    const double span_deg = rad_to_deg(span_us * servo->gain_rad_per_us());
    if (span_deg < calib::kMinSweepSpan_deg) {
      std::snprintf(message, sizeof message,
                    "the %s sweep can cover at most %.1f us, %.1f deg (nominal)%s; the calibration needs at least %.0f deg: "
                    "widen %s",
                    name, span_us, span_deg, *given ? " (its range as given)" : " within the board's limits",
                    calib::kMinSweepSpan_deg, *given ? "the range" : "the board's limits");
      throw InputError(message);
    }
  }
  // The board's limits (within rig.yaml's, when it gives narrower ones) are the calibration's:
  // recorded in the dataset's rig.yaml.
  io::DatasetRig recorded = rig;
  const auto within = [](const ServoMap& map, double low_us, double high_us) {
    return map.with_limits(std::max(map.min_us(), low_us), std::min(map.max_us(), high_us));
  };
  recorded.pan_servo = within(rig.pan_servo, limits.pan_min_us, limits.pan_max_us);
  recorded.tilt_servo = within(rig.tilt_servo, limits.tilt_min_us, limits.tilt_max_us);

  // An existing dataset: resumed (its frames read, its rig.yaml this session's) or replaced.
  std::vector<io::DatasetFrame> saved;
  const std::string rig_text = io::format_rig(recorded);
  if (options.existing == ExistingDataset::resume && fs::exists(dataset / "frames.csv")) {
    std::ifstream in(dataset / "rig.yaml", std::ios::binary);
    const std::string was((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (was != rig_text) {
      throw InputError((dataset / "rig.yaml").string() +
                       ": --resume: not the rig.yaml this session records (another --rig, --camera-file, camera or board "
                       "limits than the interrupted session's): give the same, or --overwrite to start again");
    }
    io::DatasetReadOptions read;
    read.require_rest_frame = false;
    saved = io::read_dataset(dataset, read).frames;
  } else if (options.existing == ExistingDataset::overwrite && fs::exists(dataset)) {
    for (const char* folder : {"color", "depth"}) {
      if (fs::is_directory(dataset / folder)) fs::remove_all(dataset / folder);
    }
    for (const fs::directory_entry& entry : fs::directory_iterator(dataset)) fs::remove(entry.path());
  }
  fs::create_directories(dataset / "color");
  if (depth) fs::create_directories(dataset / "depth");
  io::write_file_atomically(dataset / "rig.yaml", rig_text);
  std::vector<io::DatasetFrame> rows;
  SessionResult result;
  if (!saved.empty()) log("resuming: " + std::to_string(saved.size()) + " frames saved in " + dataset.string() +
                          " are kept where they are this session's poses");

  // One pose: move, settle, capture, write, detect (for the log and the rest frame's check).
  int station = 0;
  const auto move_and_settle = [&](double pan_us, double tilt_us) {
    if (options.cancelled && options.cancelled()) {
      throw Cancelled("the session was stopped; " + dataset.string() + " keeps the " + std::to_string(rows.size()) +
                      " frames captured (frames.csv)");
    }
    link.move(pan_us, tilt_us);
    link.wait_until_settled(options.move_timeout_s);
    link.wait_s(options.settle_s);  // on the board's clock: a simulated board's takes no real time
  };
  // `of` and `total`: the pose's place in its station's plan (station 0's plan holds every
  // frame before the further stations', so its count is the frame's); 0: not counted.
  bool reapproached = false;  // resuming: moved to the last kept frame before the first new one
  const auto capture_at = [&](double pan_us, double tilt_us, int of, int total) {
    const int index = int(rows.size());
    io::DatasetFrame row{index, pan_us, tilt_us, io::frame_image_name("color", index),
                         depth ? io::frame_image_name("depth", index) : "", station};
    cv::Mat color;
    const bool kept = std::size_t(index) < saved.size();
    if (kept) {
      // A saved frame is kept when it is this pose: found again in its image, not moved to.
      const io::DatasetFrame& was = saved[std::size_t(index)];
      if (was.pan_us != pan_us || was.tilt_us != tilt_us || was.station != station) {
        char message[400];
        std::snprintf(message, sizeof message,
                      "%s: --resume: its frame %d is %s at station %d, where this session's plan has %s at station %d: "
                      "the options (ranges, frames, stations) or the board's place differ from the interrupted "
                      "session's; give the same, or --overwrite to start again",
                      (dataset / "frames.csv").string().c_str(), index, pulses_text(was.pan_us, was.tilt_us).c_str(),
                      was.station, pulses_text(pan_us, tilt_us).c_str(), station);
        throw InputError(message);
      }
      row = was;
      camera.replay(pan_us, tilt_us);
      color = cv::imread((dataset / was.color).string(), cv::IMREAD_COLOR);
      if (color.empty()) throw FileError((dataset / was.color).string() + ": cannot read the saved frame's image");
      ++result.kept;
    } else {
      if (!saved.empty() && !reapproached) {
        // The next pose's approach must be the one the dataset implies: from the last kept frame.
        move_and_settle(saved.back().pan_us, saved.back().tilt_us);
        reapproached = true;
      }
      move_and_settle(pan_us, tilt_us);
      const CapturedFrame frame = camera.grab();
      write_png(dataset / row.color, frame.color);
      if (depth) write_png(dataset / row.depth, frame.depth);
      color = frame.color;
    }
    rows.push_back(row);
    if (!kept) {
      io::write_file_atomically(dataset / "frames.csv", io::format_frames(rows));
      if (const std::string truth = camera.truth_yaml(); !truth.empty()) io::write_file_atomically(dataset / "truth.yaml", truth);
    }
    const vision::BoardDetection found = vision::detect_board(color, rig.board.cols, rig.board.rows);
    ++result.frames;
    if (found.found) ++result.frames_with_board;
    // The frame's number is its dataset's (frame_000.png is frame 0); the count is its place
    // in the plan.
    const std::string count = total <= 0   ? ""
                              : station == 0 ? " (" + std::to_string(index + 1) + "/" + std::to_string(total) + ")"
                                             : " (station " + std::to_string(station) + ": " + std::to_string(of) + "/" +
                                                   std::to_string(total) + ")";
    log("frame " + std::to_string(index) + count + ": " + pulses_text(pan_us, tilt_us) + ", " +
        (found.found ? "board found" : "board not found (" + found.reason + ")") + (kept ? ", kept" : ""));
    return found;
  };

  const double pan_rest = quantise_pulse_us(rig.pan_servo.rest_us());
  const double tilt_rest = quantise_pulse_us(rig.tilt_servo.rest_us());
  const vision::BoardDetection rest = capture_at(pan_rest, tilt_rest, 0, 0);
  if (!rest.found) {
    const cv::Mat seen = cv::imread((dataset / rows.front().color).string(), cv::IMREAD_COLOR);
    throw InputError("the board is not in view at the rest pose (" + pulses_text(pan_rest, tilt_rest) + ": " +
                     rest.reason + "; see " + (dataset / rows.front().color).string() +
                     "): place the board so that the camera sees all of it, and start again; " +
                     vision::board_size_advice(seen, rig.board.cols, rig.board.rows));
  }
  // A joint's range: the one given, or the automatic one from a rest frame's corners.
  const auto range = [&](const std::optional<std::pair<double, double>>& given, const std::vector<Eigen::Vector2d>& rest_corners,
                         bool pan) {
    const int frames = pan ? options.pan_frames : options.tilt_frames;
    if (given) return SweepRange{given->first, given->second, frames};
    return automatic_range(rig, rest_corners, pan, options.auto_range_fraction,
                           pan ? limits.pan_min_us : limits.tilt_min_us, pan ? limits.pan_max_us : limits.tilt_max_us,
                           frames);
  };
  result.pan = range(options.pan_range_us, rest.pixels, true);
  result.tilt = range(options.tilt_range_us, rest.pixels, false);
  char line[160];
  std::snprintf(line, sizeof line, "sweep: pan %.1f..%.1f us in %d frames, tilt %.1f..%.1f us in %d frames, %d diagonal%s",
                result.pan.low_us, result.pan.high_us, result.pan.frames, result.tilt.low_us, result.tilt.high_us,
                result.tilt.frames, options.mixed.frames,
                options.pan_range_us && options.tilt_range_us ? "" : " (from the rest frame)");
  log(line);
  const std::vector<std::pair<double, double>> plan = sweep_plan(pan_rest, tilt_rest, result.pan, result.tilt, options.mixed);
  for (std::size_t k = 1; k < plan.size(); ++k) capture_at(plan[k].first, plan[k].second, int(k + 1), int(plan.size()));

  // Further stations: the board placed again, found by turning pan outward, swept about it.
  std::array<double, 2> reached{result.pan.low_us, result.pan.high_us};  // the furthest pan seen, each side
  // Resuming: a station whose sweep is complete (the saved frames go on past it) is kept as it
  // is, not asked for or searched again; true when it was.
  const auto keep_complete_station = [&]() {
    const bool later = std::any_of(saved.begin() + std::ptrdiff_t(std::min(rows.size(), saved.size())), saved.end(),
                                   [&](const io::DatasetFrame& f) { return f.station > station; });
    if (!later) return false;
    int of = 0;
    while (rows.size() < saved.size() && saved[rows.size()].station == station) {
      const io::DatasetFrame& next = saved[rows.size()];
      capture_at(next.pan_us, next.tilt_us, ++of, 0);
    }
    log("station " + std::to_string(station) + ": kept as the interrupted session swept it");
    return true;
  };
  for (station = 1; station < options.stations; ++station) {
    const bool right = station % 2 == 1;
    const std::size_t first = rows.size();
    if (keep_complete_station()) {
      for (std::size_t k = first; k < rows.size(); ++k) {
        reached[right ? 1 : 0] = right ? std::max(reached[1], rows[k].pan_us) : std::min(reached[0], rows[k].pan_us);
      }
      continue;
    }
    const double edge = reached[right ? 1 : 0];
    char instruction[320];
    std::snprintf(instruction, sizeof instruction,
                  "place the board for station %d %s of the last, where the camera sees all of it with pan at %.1f us "
                  "and about 10 deg further %s (neighbouring stations must share that travel)",
                  station, right ? "to the right" : "to the left", edge, right ? "right" : "left");
    if (options.place_board) options.place_board(station, instruction);
    camera.move_board(station);
    const SweepRange pan = find_station_range(camera, rig, options, limits, edge, right, move_and_settle, log);
    result.station_pan.push_back(pan);
    reached[right ? 1 : 0] = right ? pan.high_us : pan.low_us;
    // Back to the last frame kept, so that the next pose's approach is the one the dataset
    // implies (the calibration takes each move's direction from the frame before it).
    move_and_settle(rows.back().pan_us, rows.back().tilt_us);
    const double centre = quantise_pulse_us((pan.low_us + pan.high_us) / 2);
    std::snprintf(line, sizeof line, "station %d: pan %.1f..%.1f us in %d frames about %.1f us, tilt and diagonal poses as station 0", station,
                  pan.low_us, pan.high_us, pan.frames, centre);
    log(line);
    const std::vector<std::pair<double, double>> station_plan = sweep_plan(centre, tilt_rest, pan, result.tilt, options.mixed);
    for (std::size_t k = 0; k < station_plan.size(); ++k) {
      capture_at(station_plan[k].first, station_plan[k].second, int(k + 1), int(station_plan.size()));
    }
  }
  // Placements: the board nearer, then turned, each swept from rest as station 0 is.
  for (int k = 0; k < options.placements; ++k) {
    station = options.stations + k;
    if (keep_complete_station()) continue;
    BoardPlacement placement = standard_placements()[std::size_t(k)];
    char instruction[320];
    if (placement.turn_deg == 0.0) {
      // As near as the board at rest shows it can come wholly in view, or farther.
      placement.distance_factor = distance_placement_factor(rest.pixels, rig.board.cols, rig.camera.width, rig.camera.height);
      std::snprintf(instruction, sizeof instruction,
                    "place the board for station %d %s, at about %.2f of its first distance, facing the camera "
                    "where it sees all of it at the rest pose",
                    station, placement.distance_factor < 1.0 ? "nearer" : "farther", placement.distance_factor);
    } else {
      std::snprintf(instruction, sizeof instruction,
                    "place the board for station %d back at its first distance, turned about %.0f deg about its "
                    "vertical (its %s edge nearer the camera), where the camera sees all of it at the rest pose",
                    station, std::abs(placement.turn_deg), placement.turn_deg > 0 ? "right" : "left");
    }
    if (options.place_board) options.place_board(station, instruction);
    camera.move_board(station, placement);
    const vision::BoardDetection placed = capture_at(pan_rest, tilt_rest, 1, 0);
    if (!placed.found) {
      throw InputError("station " + std::to_string(station) + ": the board is not in view at the rest pose (" +
                       pulses_text(pan_rest, tilt_rest) + ": " + placed.reason + "; see " +
                       (dataset / rows.back().color).string() +
                       "): place it so that the camera sees all of it, and start again (the frames so far are in " +
                       dataset.string() + ")");
    }
    const SweepRange pan = range(options.pan_range_us, placed.pixels, true);
    const SweepRange tilt = range(options.tilt_range_us, placed.pixels, false);
    result.placement_ranges.push_back({pan, tilt});
    std::snprintf(line, sizeof line, "station %d: pan %.1f..%.1f us, tilt %.1f..%.1f us, diagonal poses as station 0",
                  station, pan.low_us, pan.high_us, tilt.low_us, tilt.high_us);
    log(line);
    const std::vector<std::pair<double, double>> placed_plan = sweep_plan(pan_rest, tilt_rest, pan, tilt, options.mixed);
    for (std::size_t i = 1; i < placed_plan.size(); ++i) {
      capture_at(placed_plan[i].first, placed_plan[i].second, int(i + 1), int(placed_plan.size()));
    }
  }
  if (rows.size() < saved.size()) {
    throw InputError((dataset / "frames.csv").string() + ": --resume: it holds " + std::to_string(saved.size()) +
                     " frames, more than the " + std::to_string(rows.size()) +
                     " this session plans: the options differ from the interrupted session's; give the same, or "
                     "--overwrite to start again");
  }
  if (result.kept > 0 && rows.size() == saved.size()) log("the interrupted session had captured every frame: nothing new");
  link.move(pan_rest, tilt_rest);
  link.wait_until_settled(options.move_timeout_s);
  return result;
}

}  // namespace pantilt::capture

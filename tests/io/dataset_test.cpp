// The dataset readers: a dataset written by the synthetic rig reads back; each malformed case
// stops with a message naming file, line and field.
#include "pantilt/io/dataset.hpp"

#include <gtest/gtest.h>

#include <functional>

#include <array>
#include <fstream>
#include <random>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <sstream>

#include "pantilt/core/error.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/render/dataset_writer.hpp"
#include "support/temp_dir.hpp"

namespace pantilt::io {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

void replace_in(const fs::path& path, const std::string& pattern, const std::string& replacement) {
  const std::string before = slurp(path);
  const std::string after = std::regex_replace(before, std::regex(pattern), replacement,
                                               std::regex_constants::format_first_only);
  ASSERT_NE(before, after) << pattern << " not in " << path;
  std::ofstream(path, std::ios::binary) << after;
}

/// A small RGB-D dataset from the synthetic rig, copied fresh for each case.
class DatasetMalformed : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    source_ = new testing::TempDir();
    sim::Scenario s = sim::paper_scenario(1);
    s.pan_frames = 3;
    s.tilt_frames = 3;
    // A small camera with the same field of view: the reader only looks at the PNG headers.
    PinholeCamera& camera = s.truth.camera;
    camera.width /= 8;
    camera.height /= 8;
    camera.fx /= 8;
    camera.fy /= 8;
    camera.cx = (camera.width - 1) / 2.0;
    camera.cy = (camera.height - 1) / 2.0;
    render::write_dataset(s, source_->path() / "dataset");
  }
  static void TearDownTestSuite() { delete source_; }

  void SetUp() override { fs::copy(source_->path() / "dataset", dir(), fs::copy_options::recursive); }
  fs::path dir() const { return work_.path() / "dataset"; }

  /// The message read_dataset gives, or "(no error)".
  std::string error(const DatasetReadOptions& options = {}) const {
    try {
      read_dataset(dir(), options);
    } catch (const Error& e) {
      return e.what();
    }
    return "(no error)";
  }

  static testing::TempDir* source_;
  testing::TempDir work_;
};
testing::TempDir* DatasetMalformed::source_ = nullptr;

#define EXPECT_ERROR(pattern) \
  do { const std::string message = error(); EXPECT_TRUE(std::regex_search(message, std::regex(pattern))) << message; } while (0)

TEST_F(DatasetMalformed, TheUntouchedDatasetReads) {
  const Dataset d = read_dataset(dir());
  EXPECT_EQ(d.frames.size(), 7u);
  EXPECT_EQ(d.rest_frame, 0);
  EXPECT_EQ(d.rig.board.cols, 10);
  EXPECT_DOUBLE_EQ(d.rig.depth_scale_m, 0.001);
}

// The camera section may give only the image size (the intrinsics are then estimated from
// the sweep) and may leave the distortion out (zero); a partial set of intrinsics is refused.
TEST_F(DatasetMalformed, ACameraOfOnlyItsImageSizeOrWithoutDistortionReads) {
  const PinholeCamera full = read_dataset(dir()).rig.camera;
  replace_in(dir() / "rig.yaml", "  distortion: [^\\n]*\\n", "");
  const Dataset no_distortion = read_dataset(dir());
  EXPECT_TRUE(no_distortion.rig.intrinsics_given);
  EXPECT_EQ(no_distortion.rig.camera.fx, full.fx);
  EXPECT_EQ(no_distortion.rig.camera.distortion, (std::array<double, 5>{}));
  for (const char* key : {"fx", "fy", "cx", "cy"}) replace_in(dir() / "rig.yaml", std::string("  ") + key + ": [^\\n]*\\n", "");
  const Dataset size_only = read_dataset(dir());
  EXPECT_FALSE(size_only.rig.intrinsics_given);
  EXPECT_EQ(size_only.rig.camera.width, full.width);
  EXPECT_EQ(size_only.rig.camera.fx, double(full.width));  // the nominal guess
  EXPECT_EQ(format_rig(size_only.rig).find("fx:"), std::string::npos);  // written back as it came
  replace_in(dir() / "rig.yaml", "  height: ", "  fx: 500\n  height: ");
  EXPECT_ERROR("rig.yaml:\\d+: camera: missing key 'fy'");
}

TEST_F(DatasetMalformed, MissingRigFile) {
  fs::remove(dir() / "rig.yaml");
  EXPECT_ERROR("rig.yaml: cannot open for reading");
}

TEST_F(DatasetMalformed, UnknownFormatTag) {
  replace_in(dir() / "rig.yaml", "pantilt-dataset/1", "pantilt-dataset/7");
  EXPECT_ERROR("rig.yaml:\\d+: format: is 'pantilt-dataset/7'");
}

TEST_F(DatasetMalformed, BoardTooSmall) {
  replace_in(dir() / "rig.yaml", "rows: 7", "rows: 1");
  EXPECT_ERROR("rig.yaml:\\d+: board.rows: 1 inner corners: too small to be a board");
}

// Issue 29: YAML anchors and aliases are refused where they appear (an alias bomb of nine
// levels would otherwise take hours); the board's limits, when rig.yaml gives them, are the
// nominal maps' (and so the calibration's), and must hold the rest pulse.
TEST_F(DatasetMalformed, AliasesAreRefusedAndTheBoardsLimitsAreReadAndChecked) {
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level < 10; ++level) {
    bomb += "a" + std::to_string(level) + ": &a" + std::to_string(level) + " [";
    for (int i = 0; i < 10; ++i) bomb += (i > 0 ? ", *a" : "*a") + std::to_string(level - 1);
    bomb += "]\n";
  }
  std::ostringstream read;
  read << std::ifstream(dir() / "rig.yaml").rdbuf();
  const std::string rig = read.str();
  std::ofstream(dir() / "rig.yaml") << rig << bomb;
  EXPECT_ERROR("rig.yaml:\\d+: an anchor \\(&name\\): pantilt's files hold plain values");
  std::ofstream(dir() / "rig.yaml") << rig << "  pan_min_us: 600\n  pan_max_us: 2400\n";
  const Dataset limited = read_dataset(dir());
  EXPECT_EQ(limited.rig.pan_servo.min_us(), 600);
  EXPECT_EQ(limited.rig.pan_servo.max_us(), 2400);
  EXPECT_EQ(limited.rig.tilt_servo.min_us(), 500);  // the default where none is given
  EXPECT_NE(format_rig(limited.rig).find("pan_min_us: 600"), std::string::npos);
  EXPECT_EQ(format_rig(limited.rig).find("tilt_min_us"), std::string::npos);
  std::ofstream(dir() / "rig.yaml") << rig << "  tilt_min_us: 1600\n";
  EXPECT_ERROR("rig.yaml:\\d+: servo.tilt_min_us: the limits 1600..2500 us must hold the rest pulse 1500 us");
}

// Issue 30: the templates in examples/rigs/ read, their datasheet gains in deg/us converted
// (written back in rad/us); the gain given twice is refused.
TEST(RigTemplates, EveryTemplateReadsWithItsGainInSi) {
  int read = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(PANTILT_SOURCE_DIR) / "examples" / "rigs")) {
    const DatasetRig rig = read_rig(entry.path());
    EXPECT_GT(rig.pan_servo.gain_rad_per_us(), deg_to_rad(0.05)) << entry.path();
    EXPECT_LT(rig.pan_servo.gain_rad_per_us(), deg_to_rad(0.15)) << entry.path();
    const DatasetRig again = parse_rig(format_rig(rig), "again.yaml");
    EXPECT_EQ(again.pan_servo.gain_rad_per_us(), rig.pan_servo.gain_rad_per_us());
    ++read;
  }
  EXPECT_EQ(read, 3);
  const DatasetRig sg90 = read_rig(fs::path(PANTILT_SOURCE_DIR) / "examples/rigs/webcam-640x480-sg90.yaml");
  EXPECT_EQ(sg90.tilt_servo.gain_rad_per_us(), deg_to_rad(0.095));
  EXPECT_FALSE(sg90.intrinsics_given);
  try {
    parse_rig(format_rig(sg90) + "\n", "x.yaml");
    std::string twice = format_rig(sg90);
    twice.insert(twice.find("  pan_gain_rad_per_us"), "  pan_gain_deg_per_us: 0.09\n");
    parse_rig(twice, "twice.yaml");
    ADD_FAILURE() << "the gain given twice was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("both given: give the gain once"), std::string::npos) << e.what();
  }
}

// rig.yaml as the calibration file: a key twice names both lines; a size no camera has is
// refused before any image is decoded.
TEST_F(DatasetMalformed, ARigKeyTwiceOrASizeNoCameraHas) {
  const std::string original = slurp(dir() / "rig.yaml");
  replace_in(dir() / "rig.yaml", "rows: 7", "rows: 7\n  rows: 6");
  EXPECT_ERROR("rig.yaml:(\\d+): board.rows: appears twice \\(also on line \\d+\\)");
  std::ofstream(dir() / "rig.yaml", std::ios::binary) << original;
  replace_in(dir() / "rig.yaml", "width: \\d+", "width: 30000");
  EXPECT_ERROR("rig.yaml:\\d+: camera.width: is 30000; at most 16384");
  std::ofstream(dir() / "rig.yaml", std::ios::binary) << original;
  replace_in(dir() / "rig.yaml", "square_m: [^\\n]*", "square_m: 1e300");
  EXPECT_ERROR("rig.yaml:\\d+: board.square_m: is 1e\\+300; it must lie within");
}

TEST_F(DatasetMalformed, ADepthScaleThatIsNotPositive) {
  replace_in(dir() / "rig.yaml", "depth_scale_m: [^\\n]*\\n", "depth_scale_m: 0\n");
  EXPECT_ERROR("rig.yaml:\\d+: camera.depth_scale_m");
}

// An RGB camera's rig.yaml need not say how depth images are scaled: millimetres then.
TEST_F(DatasetMalformed, AMissingDepthScaleIsMillimetres) {
  replace_in(dir() / "rig.yaml", "  depth_scale_m: [^\\n]*\\n", "");
  EXPECT_DOUBLE_EQ(read_dataset(dir()).rig.depth_scale_m, 0.001);
}

/// frames.csv with a station column: `station_of(row)` for each data row (0-based).
void add_station_column(const fs::path& frames_csv, const std::function<int(int)>& station_of) {
  std::istringstream lines(slurp(frames_csv));
  std::string text;
  std::string line;
  for (int row = -1; std::getline(lines, line); ++row) text += line + (row < 0 ? ",station" : "," + std::to_string(station_of(row))) + "\n";
  std::ofstream(frames_csv, std::ios::binary) << text;
}

// The optional station column: each frame's board placement, written back only when one is
// not 0 (a one-station dataset's frames.csv stays as it was).
TEST_F(DatasetMalformed, AStationColumnSaysWhereEachFramesBoardWas) {
  EXPECT_EQ(read_dataset(dir()).frames.back().station, 0);  // no column: station 0
  add_station_column(dir() / "frames.csv", [](int row) { return row < 4 ? 0 : 2; });
  const Dataset d = read_dataset(dir());
  ASSERT_EQ(d.frames.size(), 7u);
  EXPECT_EQ(d.frames[3].station, 0);
  EXPECT_EQ(d.frames[4].station, 2);
  EXPECT_EQ(parse_frames(format_frames(d.frames), "again").back().station, 2);
  EXPECT_EQ(format_frames(d.frames).rfind(std::string(kFramesStationHeader) + "\n", 0), 0u);
  std::vector<DatasetFrame> one_station = d.frames;
  for (DatasetFrame& f : one_station) f.station = 0;
  EXPECT_EQ(format_frames(one_station).rfind(std::string(kFramesHeader) + "\n", 0), 0u);
}

TEST_F(DatasetMalformed, TheRestFrameAwayFromStationZeroOrABadStation) {
  add_station_column(dir() / "frames.csv", [](int row) { return row == 0 ? 1 : 0; });
  EXPECT_ERROR("frames.csv:2: station: the rest frame \\(frame 0\\) is at station 1");
  fs::remove_all(dir());
  fs::copy(source_->path() / "dataset", dir(), fs::copy_options::recursive);
  add_station_column(dir() / "frames.csv", [](int row) { return row == 2 ? -1 : 0; });
  EXPECT_ERROR("frames.csv:4: station: '-1' is not a whole number from 0 to 1000000000");
}

TEST_F(DatasetMalformed, WrongFramesHeader) {
  replace_in(dir() / "frames.csv", "frame,pan_us", "frame,pan");
  EXPECT_ERROR("frames.csv:1: the header is 'frame,pan,tilt_us,color,depth'");
}

TEST_F(DatasetMalformed, PulseThatIsNotANumber) {
  replace_in(dir() / "frames.csv", "\\n2,([^,]*),", "\n2,fast,");
  EXPECT_ERROR("frames.csv:4: pan_us: 'fast' is not a decimal number");
}

// A mistyped pulse no servo takes is refused naming its line, before it can bend a fit: a
// sign, a digit too many, a hexadecimal or an exponent out of range.
TEST_F(DatasetMalformed, PulsesOutsideTheFirmwaresRangeOrNotDecimal) {
  const struct {
    const char* pulse;
    const char* message;
  } cases[] = {{"-1300", "'-1300' is outside 500..2500 us, the pulses the firmware takes"},
               {"3000", "'3000' is outside 500..2500 us"},
               {"99999", "'99999' is outside 500..2500 us"},
               {"1e308", "'1e308' is outside 500..2500 us"},
               {"0x51C", "'0x51C' is not a decimal number"},
               {"inf", "'inf' is not a decimal number"},
               {"1e999", "'1e999' is not a finite number"}};
  const std::string original = slurp(dir() / "frames.csv");
  for (const auto& c : cases) {
    std::ofstream(dir() / "frames.csv", std::ios::binary) << original;
    replace_in(dir() / "frames.csv", "\\n2,[^,]*,([^,]*),", std::string("\n2,$1,") + c.pulse + ",");
    EXPECT_ERROR(std::string("frames.csv:4: tilt_us: ") + c.message);
  }
}

// A UTF-8 byte order mark (as some spreadsheets write) is not part of the header.
TEST_F(DatasetMalformed, AByteOrderMarkBeforeTheHeaderIsAccepted) {
  const std::string frames = slurp(dir() / "frames.csv");
  std::ofstream(dir() / "frames.csv", std::ios::binary) << "\xEF\xBB\xBF" << frames;
  EXPECT_EQ(error(), "(no error)");
}

// Images are named relative to the dataset directory and stay inside it; a directory or a
// device named as an image is said to be one.
TEST_F(DatasetMalformed, ImagePathsStayInsideTheDatasetAndNameWhatTheyAre) {
  const std::string original = slurp(dir() / "frames.csv");
  for (const char* outside : {"/etc/shadow", "../outside.png", "color/../../outside.png"}) {
    std::ofstream(dir() / "frames.csv", std::ios::binary) << original;
    replace_in(dir() / "frames.csv", "color/frame_002.png", outside);
    EXPECT_ERROR(std::string("frames.csv:4: color: '") + outside + "' leads outside the dataset directory");
  }
  std::ofstream(dir() / "frames.csv", std::ios::binary) << original;
  replace_in(dir() / "frames.csv", "color/frame_002.png", "color");
  EXPECT_ERROR("frames.csv:4: color: .*color is a directory, not an image");
  replace_in(dir() / "frames.csv", "depth/frame_003.png", "../../../../../../dev/null");
  EXPECT_ERROR("frames.csv:5: depth: '../../../../../../dev/null' leads outside");
  fs::remove(dir() / "depth" / "frame_003.png");
  fs::create_symlink("/dev/null", dir() / "depth" / "frame_003.png");
  std::ofstream(dir() / "frames.csv", std::ios::binary) << original;
  EXPECT_ERROR("frames.csv:5: depth: .*depth/frame_003.png is not a regular file \\(a device or a pipe\\), not an image");
}

TEST_F(DatasetMalformed, DuplicateFrameNumber) {
  replace_in(dir() / "frames.csv", "\\n3,", "\n2,");
  EXPECT_ERROR("frames.csv:5: frame: frame 2 appears twice \\(also on line 4\\)");
}

TEST_F(DatasetMalformed, WrongFieldCount) {
  replace_in(dir() / "frames.csv", "\\n4,([^,]*),", "\n4,");
  EXPECT_ERROR("frames.csv:6: 4 fields; expected 5");
}

TEST_F(DatasetMalformed, MissingImage) {
  fs::remove(dir() / "color" / "frame_002.png");
  EXPECT_ERROR("frames.csv:4: color: .*color/frame_002.png does not exist");
}

TEST_F(DatasetMalformed, WrongImageSize) {
  cv::imwrite((dir() / "color" / "frame_001.png").string(), cv::Mat(100, 64, CV_8UC3, cv::Scalar(0)));
  EXPECT_ERROR("color/frame_001.png: 64 x 100 pixels; rig.yaml's camera is 240 x 135");
}

TEST_F(DatasetMalformed, DepthImageOfTheWrongBitDepth) {
  cv::imwrite((dir() / "depth" / "frame_003.png").string(), cv::Mat(135, 240, CV_8UC1, cv::Scalar(0)));
  EXPECT_ERROR("depth/frame_003.png: a 8-bit 1-channel PNG; a depth image must be 16-bit single-channel");
}

TEST_F(DatasetMalformed, NotAnImage) {
  std::ofstream(dir() / "color" / "frame_000.png") << "GIF89a";
  EXPECT_ERROR("color/frame_000.png: not an image pantilt reads \\(PNG, JPEG, BMP, TIFF, WebP or PNM\\)");
  std::ofstream(dir() / "color" / "frame_000.png") << "II*";
  EXPECT_ERROR("color/frame_000.png: not an image pantilt reads");
  std::ofstream(dir() / "color" / "frame_000.png") << std::string("II*\0\xff\xff\xff\x7f", 8);
  EXPECT_ERROR("color/frame_000.png: a TIFF file whose image directory is missing \\(truncated\\?\\)");
  std::ofstream(dir() / "color" / "frame_000.png") << "P6 64";
  EXPECT_ERROR("color/frame_000.png: a PNM file whose header is not width, height and largest value");
}

// Colour images may be any of the formats OpenCV reads for 8-bit colour (their sizes read
// from their headers before any decoding); depth is a 16-bit PNG or TIFF.
TEST_F(DatasetMalformed, ColourImagesMayBeAnyCommonFormatDepthPngOrTiff) {
  const cv::Mat colour = cv::imread((dir() / "color" / "frame_001.png").string());
  const std::array<std::pair<const char*, const char*>, 6> formats{
      {{"jpg", "JPEG"}, {"bmp", "BMP"}, {"tiff", "TIFF"}, {"webp", "WebP"}, {"ppm", "PNM"}, {"png", "PNG"}}};
  for (const auto& [extension, format] : formats) {
    SCOPED_TRACE(extension);
    const std::string name = std::string("color/frame_001.") + extension;
    ASSERT_TRUE(cv::imwrite((dir() / name).string(), colour));
    replace_in(dir() / "frames.csv", "color/frame_001\\.[a-z]+", name);
    EXPECT_EQ(error(), "(no error)");
    const ImageInfo info = read_image_info(dir() / name);
    EXPECT_EQ(std::string(info.format), format);
    EXPECT_EQ(info.width, 240);
    EXPECT_EQ(info.height, 135);
    EXPECT_EQ(info.channels, 3);
    EXPECT_EQ(info.bit_depth, 8);
    const std::string wrong = std::string("color/frame_002.") + extension;
    cv::imwrite((dir() / wrong).string(), cv::Mat(100, 64, CV_8UC3, cv::Scalar(0)));
    const bool png = std::string(extension) == "png";
    if (!png) replace_in(dir() / "frames.csv", "color/frame_002\\.[a-z]+", wrong);
    EXPECT_ERROR(wrong + ": 64 x 100 pixels; rig.yaml's camera is 240 x 135");
    cv::imwrite((dir() / "color" / "frame_002.png").string(), colour);
    if (!png) replace_in(dir() / "frames.csv", "color/frame_002\\.[a-z]+", "color/frame_002.png");
  }
  // Depth: a 16-bit TIFF reads, an 8-bit one and a lossy format do not.
  const cv::Mat depth = cv::imread((dir() / "depth" / "frame_000.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16UC1);
  ASSERT_TRUE(cv::imwrite((dir() / "depth" / "frame_000.tiff").string(), depth));
  replace_in(dir() / "frames.csv", "depth/frame_000.png", "depth/frame_000.tiff");
  EXPECT_EQ(error(), "(no error)");
  ASSERT_TRUE(cv::imwrite((dir() / "depth" / "frame_000.tiff").string(), cv::Mat(135, 240, CV_8UC1, cv::Scalar(0))));
  EXPECT_ERROR("depth/frame_000.tiff: a 8-bit 1-channel TIFF; a depth image must be 16-bit single-channel");
  ASSERT_TRUE(cv::imwrite((dir() / "depth" / "frame_000.jpg").string(), colour));
  replace_in(dir() / "frames.csv", "depth/frame_000.tiff", "depth/frame_000.jpg");
  EXPECT_ERROR("depth/frame_000.jpg: a JPEG file; a depth image must be a 16-bit single-channel PNG or TIFF");
}

// The header readers against OpenCV's decoders: random sizes, grey and colour, in every
// format, read the size and channels that imread then decodes.
TEST(ImageInfo, HeadersSayWhatOpenCvDecodes) {
  std::mt19937 rng(7);
  testing::TempDir dir;
  for (int trial = 0; trial < 60; ++trial) {
    const int width = std::uniform_int_distribution<int>(1, 900)(rng);
    const int height = std::uniform_int_distribution<int>(1, 900)(rng);
    const bool grey = trial % 3 == 0;
    const bool sixteen = trial % 4 == 1 && grey;
    cv::Mat image(height, width, sixteen ? CV_16UC1 : grey ? CV_8UC1 : CV_8UC3);
    cv::randu(image, 0, sixteen ? 65535 : 255);
    for (const char* extension : {"png", "jpg", "bmp", "tiff", "webp", "pgm", "ppm"}) {
      const std::string e = extension;
      if (sixteen && e != "png" && e != "tiff" && e != "pgm") continue;
      if ((e == "pgm" && !grey) || (e == "ppm" && grey)) continue;
      const fs::path path = dir.path() / ("image." + e);
      // WebP: lossless (OpenCV's default) and lossy, whose headers differ.
      const std::vector<int> parameters{cv::IMWRITE_WEBP_QUALITY, trial % 2 == 0 ? 101 : 90};
      ASSERT_TRUE(cv::imwrite(path.string(), image, parameters)) << path;
      const cv::Mat decoded = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
      const ImageInfo info = read_image_info(path);
      SCOPED_TRACE(e + " " + std::to_string(width) + " x " + std::to_string(height));
      EXPECT_EQ(info.width, decoded.cols);
      EXPECT_EQ(info.height, decoded.rows);
      EXPECT_EQ(info.channels, decoded.channels());
      EXPECT_EQ(info.bit_depth, decoded.depth() == CV_16U ? 16 : 8);
    }
  }
}

TEST_F(DatasetMalformed, NoRestFrameUnlessAllowed) {
  replace_in(dir() / "frames.csv", "\\n0,1500,1500,", "\n0,1500,1501,");
  EXPECT_ERROR("frames.csv: no frame has the rest pulses \\(pan 1500 us, tilt 1500 us");
  DatasetReadOptions options;
  options.require_rest_frame = false;
  EXPECT_EQ(read_dataset(dir(), options).rest_frame, -1);
}

TEST_F(DatasetMalformed, CornerOutsideTheBoard) {
  replace_in(dir() / "corners.csv", "\\n0,0,9,", "\n0,0,10,");
  EXPECT_ERROR("corners.csv:\\d+: col: 10 is outside the board's cols 0..9");
}

TEST_F(DatasetMalformed, CornerOfAnUnknownFrame) {
  replace_in(dir() / "corners.csv", "\\n0,0,0,", "\n42,0,0,");
  EXPECT_ERROR("corners.csv:2: frame: frame 42 is not in frames.csv");
}

TEST_F(DatasetMalformed, DuplicateCorner) {
  replace_in(dir() / "corners.csv", "\\n0,0,1,", "\n0,0,0,");
  EXPECT_ERROR("corners.csv:3: frame: corner \\(0, 0\\) of frame 0 appears twice \\(also on line 2\\)");
}

TEST_F(DatasetMalformed, NonFiniteCorner) {
  replace_in(dir() / "corners.csv", "\\n0,0,0,([^,]*),", "\n0,0,0,nan,");
  EXPECT_ERROR("corners.csv:2: x_m: 'nan' is not a decimal number");
}

TEST_F(DatasetMalformed, MissingDirectory) {
  EXPECT_THROW(read_dataset(work_.path() / "nothing"), FileError);
}

}  // namespace
}  // namespace pantilt::io

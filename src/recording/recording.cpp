// Reading a recording back: the CSV streams into per-period maps, plant.yaml for the period.
#include "vbic/recording/recording.hpp"

#include "csv_rows.hpp"
#include "vbic/io/image.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vbic::recording {
namespace fs = std::filesystem;
namespace {

// The rows of a data.csv, each split at commas, with the line number for messages; `#` lines skipped.
struct CsvRow {
  int line = 0;
  std::vector<std::string> cells;
};

std::vector<CsvRow> read_csv(const fs::path& path, std::size_t columns) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("recording: cannot open '" + path.string() + "'");
  std::vector<CsvRow> rows;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.empty() || text[0] == '#') continue;
    CsvRow row{line, {}};
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = text.find(',', start);
      row.cells.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (row.cells.size() != columns) {
      throw std::runtime_error("recording: " + path.string() + ":" + std::to_string(line) + ": " +
                               std::to_string(row.cells.size()) + " columns, expected " + std::to_string(columns));
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

[[noreturn]] void bad_cell(const fs::path& path, const CsvRow& row, std::size_t i, const char* expected) {
  throw std::runtime_error("recording: " + path.string() + ":" + std::to_string(row.line) + ": column " + std::to_string(i + 1) +
                           " '" + row.cells[i] + "' is not " + expected);
}

double number(const fs::path& path, const CsvRow& row, std::size_t i) {
  const std::string& cell = row.cells[i];
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(cell.c_str(), &end);
  // An underflow (a subnormal, as a simulator's decaying signal gives) is a finite number and
  // reads back to the bit; only an overflow is out of range.
  const bool overflow = errno == ERANGE && std::abs(value) == HUGE_VAL;
  if (cell.empty() || end != cell.c_str() + cell.size() || overflow || !std::isfinite(value)) {
    bad_cell(path, row, i, "a finite number");
  }
  return value;
}

std::int64_t integer(const fs::path& path, const CsvRow& row, std::size_t i) {
  const std::string& cell = row.cells[i];
  char* end = nullptr;
  errno = 0;
  const long long value = std::strtoll(cell.c_str(), &end, 10);
  if (cell.empty() || end != cell.c_str() + cell.size() || errno == ERANGE) bad_cell(path, row, i, "an integer");
  return value;
}

// The period a row belongs to: its `step` column where it has one, checked against its timestamp.
std::int64_t row_step(const fs::path& path, const CsvRow& row, double step_s, bool has_step_column) {
  const std::int64_t from_stamp = detail::step_of(integer(path, row, 0), step_s);
  if (!has_step_column) return from_stamp;
  const std::int64_t step = integer(path, row, 1);
  if (step != from_stamp) bad_cell(path, row, 1, "the period of the row's timestamp");
  return step;
}

template <typename T>
void insert_once(std::map<std::int64_t, T>& map, std::int64_t step, T value, const fs::path& path, const CsvRow& row) {
  if (!map.emplace(step, std::move(value)).second) {
    throw std::runtime_error("recording: " + path.string() + ":" + std::to_string(row.line) + ": a second row for period " +
                             std::to_string(step));
  }
}

}  // namespace

Recording read_recording(const fs::path& dir) {
  Recording rec;
  rec.dir = dir;
  const fs::path mav0 = dir / "mav0";
  const fs::path plant_yaml = mav0 / "plant.yaml";
  std::error_code ec;
  if (!fs::is_regular_file(plant_yaml, ec)) {
    throw std::runtime_error("recording: '" + plant_yaml.string() + "' not found; expected a folder written by `vbic run --record`");
  }
  YAML::Node plant;
  std::vector<YAML::Node> rest;
  try {
    plant = YAML::LoadFile(plant_yaml.string());
    rec.step_s = plant["step_s"].as<double>();
    rec.first_step = plant["first_step"].as<std::int64_t>();
    const std::string camera = plant["camera"].as<std::string>();
    if (camera == "stereo") rec.camera = Recording::Camera::stereo;
    else if (camera == "rgbd") rec.camera = Recording::Camera::rgbd;
    else if (camera != "none") throw std::runtime_error("camera '" + camera + "' (expected stereo, rgbd or none)");
    if (plant["epoch_ns"].as<std::int64_t>() != kEpochNs) throw std::runtime_error("epoch_ns is not " + std::to_string(kEpochNs));
    for (const YAML::Node& call : plant["imu_at_rest"]) rest.push_back(call);
  } catch (const std::exception& e) {
    throw std::runtime_error("recording: " + plant_yaml.string() + ": " + e.what());
  }
  if (!(std::isfinite(rec.step_s) && rec.step_s > 0)) throw std::runtime_error("recording: " + plant_yaml.string() + ": step_s must be > 0");

  const fs::path imu_csv = mav0 / "imu0" / "data.csv";
  const std::vector<CsvRow> imu_rows = read_csv(imu_csv, 7);
  std::vector<char> at_rest(imu_rows.size(), 0);
  for (const YAML::Node& call : rest) {
    RestCall out;
    out.step = call["step"].as<std::int64_t>();
    out.duration_s = call["duration_s"].as<double>();
    const auto first = call["first_row"].as<std::size_t>(), rows = call["rows"].as<std::size_t>();
    if (first + rows > imu_rows.size()) throw std::runtime_error("recording: " + plant_yaml.string() + ": imu_at_rest rows beyond imu0");
    for (std::size_t r = first; r < first + rows; ++r) {
      at_rest[r] = 1;
      robot::ImuSample s;
      s.time_s = rec.time_of(row_step(imu_csv, imu_rows[r], rec.step_s, false));
      for (int i = 0; i < 3; ++i) s.gyro_B[i] = number(imu_csv, imu_rows[r], 1 + i), s.accel_B[i] = number(imu_csv, imu_rows[r], 4 + i);
      out.samples.push_back(s);
    }
    rec.imu_at_rest.push_back(std::move(out));
  }
  for (std::size_t r = 0; r < imu_rows.size(); ++r) {
    if (at_rest[r]) continue;
    const std::int64_t step = row_step(imu_csv, imu_rows[r], rec.step_s, false);
    robot::ImuSample s;
    s.time_s = rec.time_of(step);
    for (int i = 0; i < 3; ++i) s.gyro_B[i] = number(imu_csv, imu_rows[r], 1 + i), s.accel_B[i] = number(imu_csv, imu_rows[r], 4 + i);
    insert_once(rec.imu, step, s, imu_csv, imu_rows[r]);
  }

  const fs::path mocap_csv = mav0 / "mocap0" / "data.csv";
  for (const CsvRow& row : read_csv(mocap_csv, 21)) {
    const std::int64_t step = row_step(mocap_csv, row, rec.step_s, true);
    const std::int64_t delivered = integer(mocap_csv, row, 2);
    if (delivered != 0 && delivered != 1) bad_cell(mocap_csv, row, 2, "0 or 1");
    std::optional<robot::BodyState> state;
    if (delivered) {
      robot::BodyState b;
      Eigen::Matrix3d R;
      for (int k = 0; k < 9; ++k) R(k / 3, k % 3) = number(mocap_csv, row, 3 + static_cast<std::size_t>(k));
      b.X_WB.linear() = R;
      for (int i = 0; i < 3; ++i) b.X_WB.translation()[i] = number(mocap_csv, row, 12 + static_cast<std::size_t>(i));
      for (int i = 0; i < 6; ++i) b.V_B[i] = number(mocap_csv, row, 15 + static_cast<std::size_t>(i));
      state = b;
    }
    insert_once(rec.motion_capture, step, state, mocap_csv, row);
  }

  const fs::path wrench_csv = mav0 / "wrench0" / "data.csv";
  for (const CsvRow& row : read_csv(wrench_csv, 8)) {
    geometry::Wrenchd W;
    for (int i = 0; i < 6; ++i) W[i] = number(wrench_csv, row, 2 + static_cast<std::size_t>(i));
    insert_once(rec.force_torque, row_step(wrench_csv, row, rec.step_s, true), W, wrench_csv, row);
  }

  const fs::path rotors_csv = mav0 / "rotors0" / "data.csv";
  const auto thrusts = plant["thrusts"].as<std::size_t>();
  for (const CsvRow& row : read_csv(rotors_csv, 2 + thrusts)) {
    Eigen::VectorXd f(static_cast<Eigen::Index>(thrusts));
    for (std::size_t i = 0; i < thrusts; ++i) f[static_cast<Eigen::Index>(i)] = number(rotors_csv, row, 2 + i);
    insert_once(rec.commands, row_step(rotors_csv, row, rec.step_s, true), f, rotors_csv, row);
  }

  if (rec.camera != Recording::Camera::none) {
    const fs::path cam_csv = mav0 / "cam0" / "data.csv";
    for (const CsvRow& row : read_csv(cam_csv, 2)) {
      const std::string stem = row.cells[0];
      if (row.cells[1] != stem + ".png") bad_cell(cam_csv, row, 1, "<timestamp>.png");
      insert_once(rec.frames, row_step(cam_csv, row, rec.step_s, false), stem, cam_csv, row);
    }
  }

  // A mission's recording: its phase changes (the mission file is read by the replay).
  const fs::path phases_csv = mav0 / "phases0" / "data.csv";
  if (fs::is_regular_file(phases_csv, ec)) {
    for (const CsvRow& row : read_csv(phases_csv, 2)) rec.phases.push_back({integer(phases_csv, row, 0) - kEpochNs, row.cells[1]});
  }
  return rec;
}

perception::CameraImages Recording::images(std::int64_t step) const {
  const auto it = frames.find(step);
  if (it == frames.end()) throw std::runtime_error("recording: no camera frame in period " + std::to_string(step));
  const fs::path mav0 = dir / "mav0";
  perception::CameraImages images;
  images.timestamp_s = time_of(step);
  images.colour = io::read_rgb_image(mav0 / "cam0" / "data" / (it->second + ".png"));
  if (camera == Camera::stereo) {
    images.right = io::read_rgb_image(mav0 / "cam1" / "data" / (it->second + ".png"));
  } else {
    images.depth = io::read_depth_tiff(mav0 / "depth0" / "data" / (it->second + ".tiff"));
  }
  return images;
}

}  // namespace vbic::recording

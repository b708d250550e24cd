// Each footpoint of a `vbic run` against the true target (the paper's Figs. 6 and 7 colour the
// projected curve by it): reads RUN_DIR/footpoints.ply (the plan the slide followed, as
// metrics.json measures it), places the scenario's mesh at its pose and writes, per footpoint,
// its distance to the true surface and its normal's angle to the true normal there
// (scenario::MeshGroundTruth, the evaluation `vbic run` itself uses).
//
//   run_footpoint_errors SCENARIO.yaml RUN_DIR OUT.csv
//
// Prints the RMS distance and the mean normal error over the ok footpoints; they equal
// metrics.json's planning.footpoint_rmse_m and normal_mean_err_deg up to the PLY's float
// rounding (tests/tools/paper_figures_test.sh checks it).
#include "vbic/io/triangle_mesh.hpp"
#include "vbic/scenario/mesh_ground_truth.hpp"
#include "vbic/scenario/scenario_file.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <iterator>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

struct PlyFootpoint {
  Eigen::Vector3d p_W, n_W;
  int sample = 0;
  int status = 0;
};

// footpoints.ply exactly as io::write_footpoints_ply writes it: float x y z nx ny nz, int
// sample, uchar status, float normal_sigma_deg, binary little-endian (this tool runs on x86).
std::vector<PlyFootpoint> read_footpoints(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open '" + path + "'");
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string end = "end_header\n";
  const std::size_t body = data.find(end);
  if (body == std::string::npos) throw std::runtime_error("'" + path + "': no end_header");
  std::istringstream header(data.substr(0, body));
  std::string line, properties;
  std::size_t count = 0;
  while (std::getline(header, line)) {
    if (line.rfind("element vertex ", 0) == 0) count = std::stoul(line.substr(15));
    if (line.rfind("property ", 0) == 0) properties += line.substr(9) + ";";
  }
  const std::string expected =
      "float x;float y;float z;float nx;float ny;float nz;int sample;uchar status;float normal_sigma_deg;";
  if (properties != expected) throw std::runtime_error("'" + path + "': not vbic's footpoints.ply layout");
  constexpr std::size_t kStride = 6 * 4 + 4 + 1 + 4;
  const char* p = data.data() + body + end.size();
  if (data.size() < body + end.size() + count * kStride) throw std::runtime_error("'" + path + "': truncated");
  std::vector<PlyFootpoint> out(count);
  for (std::size_t k = 0; k < count; ++k, p += kStride) {
    float f[6];
    std::memcpy(f, p, sizeof f);
    std::int32_t sample = 0;
    std::memcpy(&sample, p + 24, 4);
    out[k].p_W = Eigen::Vector3d(f[0], f[1], f[2]);
    out[k].n_W = Eigen::Vector3d(f[3], f[4], f[5]);
    out[k].sample = sample;
    out[k].status = static_cast<unsigned char>(p[28]);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace vbic;
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s SCENARIO.yaml RUN_DIR OUT.csv\n", argv[0]);
    return 2;
  }
  try {
    const scenario::ScenarioFile sc = scenario::load_scenario_file(argv[1]);
    const scenario::MeshGroundTruth truth(io::load_mesh(sc.target.mesh), sc.target.X_WT);
    const std::vector<PlyFootpoint> fps = read_footpoints(std::string(argv[2]) + "/footpoints.ply");
    std::ofstream csv(argv[3]);
    csv.precision(9);
    csv << "sample,status,x,y,z,nx,ny,nz,err_mm,normal_err_deg\n";
    int ok = 0;
    double sum_sq = 0, sum_angle = 0;
    for (const PlyFootpoint& f : fps) {
      double err_mm = NAN, angle_deg = NAN;
      if (f.status == 0) {
        const scenario::ClosestPoint c = truth.closest(f.p_W);
        // The PLY's normal is a float: renormalise before the angle, as n_WF was unit.
        angle_deg = std::acos(std::clamp(f.n_W.normalized().dot(c.n_W), -1.0, 1.0)) * 180.0 / std::numbers::pi;
        err_mm = c.distance_m * 1e3;
        ++ok;
        sum_sq += c.distance_m * c.distance_m;
        sum_angle += angle_deg;
      }
      csv << f.sample << ',' << f.status << ',' << f.p_W.x() << ',' << f.p_W.y() << ',' << f.p_W.z() << ','
          << f.n_W.x() << ',' << f.n_W.y() << ',' << f.n_W.z() << ',' << err_mm << ',' << angle_deg << '\n';
    }
    std::printf("footpoints %d ok, rms_err_m %.9g, normal_mean_err_deg %.9g\n", ok, ok ? std::sqrt(sum_sq / ok) : NAN,
                ok ? sum_angle / ok : NAN);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "run_footpoint_errors: %s\n", e.what());
    return 1;
  }
  return 0;
}

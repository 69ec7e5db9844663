// edgegrasp-calibrate: fits the camera's table extrinsic from marked points, or checks a
// calibration by mapping a pixel to the table. Usage:
//   edgegrasp-calibrate --intrinsics K.json --points points.csv --out calib.json
//                       [--table-height-mm H] [--description TEXT]
//   edgegrasp-calibrate --check calib.json --pixel U V [--height-mm H] [--image-size W H]
// points.csv: "u,v,x_mm,y_mm" per line (edge_fw/calib/README.md). The fit prints every point's
// residual, the RMS and max residual (px) and the pose; exit 0 on success, 1 on a usage error,
// 2 on bad input (the message names the file, line or field).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Dense>

#include "edgegrasp/edge_fw/calib/calibration.hpp"
#include "edgegrasp/edge_fw/calib/calibration_json.hpp"
#include "edgegrasp/edge_fw/calib/point_file.hpp"
#include "edgegrasp/edge_fw/calib/table_fit.hpp"

namespace {

using namespace edgegrasp::edge_fw::calib;
using edgegrasp::int8::Error;
using edgegrasp::int8::Result;

constexpr int kUsage = 1;
constexpr int kBadInput = 2;

int fail(const Error& e) {
  std::fprintf(stderr, "edgegrasp-calibrate: %s (%s)\n", e.describe().c_str(),
               std::string(edgegrasp::int8::to_string(e.code)).c_str());
  return kBadInput;
}

void print_pose(const Calibration& c) {
  const Eigen::Matrix3d& r = c.T_base_camera.rotation;
  const Eigen::Vector3d& t = c.T_base_camera.translation;
  std::printf(
      "T_base_camera.rotation: [[%.9f, %.9f, %.9f], [%.9f, %.9f, %.9f], [%.9f, %.9f, %.9f]]\n",
      r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2));
  std::printf("T_base_camera.translation_mm: [%.4f, %.4f, %.4f]\n", t.x(), t.y(), t.z());
  const Eigen::Vector3d axis = r.col(2);  // the optical axis in the base frame
  const double tilt = std::acos(std::clamp(-axis.dot(c.table.normal), -1.0, 1.0));
  std::printf("camera_height_above_table_mm: %.4f\n", c.table.height_of(t));
  std::printf("optical_axis_tilt_deg: %.4f\n", tilt * 180.0 / std::numbers::pi);
}

int run_fit(const std::string& intrinsics_path, const std::string& points_path,
            const std::string& out_path, double table_height_mm, const std::string& description) {
  edgegrasp::int8::Result<Intrinsics> k = load_intrinsics(intrinsics_path);
  if (!k) return fail(k.error());
  edgegrasp::int8::Result<std::vector<PointCorrespondence>> points = load_point_csv(points_path);
  if (!points) return fail(points.error());
  edgegrasp::int8::Result<FitResult> fit = fit_table_extrinsic(*k, *points);
  if (!fit) return fail(fit.error());

  std::printf("points: %zu\n", points->size());
  for (std::size_t i = 0; i < points->size(); ++i) {
    const PointCorrespondence& p = (*points)[i];
    std::printf("point %zu: pixel (%.3f, %.3f) table (%.3f, %.3f) mm residual_px %.4f\n", i,
                p.pixel.x(), p.pixel.y(), p.table_mm.x(), p.table_mm.y(), fit->residuals_px[i]);
  }
  std::printf("rms_px: %.4f\n", fit->rms_px);
  std::printf("max_px: %.4f\n", fit->max_px);
  std::printf("initial_rms_px: %.4f\n", fit->initial_rms_px);
  std::printf("iterations: %d\n", fit->iterations);
  Calibration c = calibration_from_fit(*k, *fit, table_height_mm);
  c.description = description;
  print_pose(c);
  if (auto saved = save_calibration(c, out_path); !saved) return fail(saved.error());
  std::printf("wrote %s\n", out_path.c_str());
  return 0;
}

int run_check(const std::string& calib_path, const std::vector<double>& pixel, double height_mm,
              const std::vector<int>& image_size) {
  edgegrasp::int8::Result<Calibration> c = load_calibration(calib_path);
  if (!c) return fail(c.error());
  Calibration calib = *c;
  if (image_size.size() == 2) {
    edgegrasp::int8::Result<Calibration> scaled =
        at_resolution(calib, image_size[0], image_size[1]);
    if (!scaled) return fail(scaled.error());
    calib = *scaled;
  }
  edgegrasp::int8::Result<Eigen::Vector3d> p =
      pixel_to_table(calib, Eigen::Vector2d(pixel[0], pixel[1]), height_mm);
  if (!p) return fail(p.error());
  std::printf("pixel (%.3f, %.3f) at %dx%d -> base (%.4f, %.4f, %.4f) mm\n", pixel[0], pixel[1],
              calib.intrinsics.image_width, calib.intrinsics.image_height, p->x(), p->y(), p->z());
  print_pose(calib);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Fit the camera's table extrinsic from marked points, or check a calibration."};
  std::string intrinsics_path, points_path, out_path, check_path, description;
  double table_height_mm = 0.0;
  double height_mm = 0.0;
  std::vector<double> pixel;
  std::vector<int> image_size;
  auto* intr =
      app.add_option("--intrinsics", intrinsics_path,
                     "JSON with \"version\" and \"intrinsics\" (a calibration file works)");
  auto* pts = app.add_option("--points", points_path, "CSV of u,v,x_mm,y_mm per line");
  auto* out = app.add_option("--out", out_path, "calibration JSON to write");
  auto* table = app.add_option("--table-height-mm", table_height_mm,
                               "height of the table surface in the base frame (mm, default 0)");
  auto* desc = app.add_option("--description", description, "free text stored in the file");
  auto* check = app.add_option("--check", check_path, "calibration JSON to check with --pixel");
  auto* pix = app.add_option("--pixel", pixel, "U V: pixel to map to the table (with --check)")
                  ->expected(2);
  auto* height = app.add_option("--height-mm", height_mm,
                                "with --check: height above the table of the plane (mm)");
  auto* size = app.add_option("--image-size", image_size,
                              "with --check: W H of the frame the pixel is in (default: the "
                              "calibration's)")
                   ->expected(2);
  for (auto* o : {intr, pts, out, table, desc}) o->excludes(check);
  pix->needs(check);
  height->needs(check);
  size->needs(check);
  try {
    app.parse(argc, argv);
    if (check->count() == 0 && (intr->count() == 0 || pts->count() == 0 || out->count() == 0)) {
      throw CLI::ValidationError("fit",
                                 "--intrinsics, --points and --out are required (or --check)");
    }
    if (check->count() != 0 && pix->count() == 0) {
      throw CLI::ValidationError("check", "--check needs --pixel U V");
    }
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kUsage;
  }
  if (!std::isfinite(table_height_mm) || !std::isfinite(height_mm)) {
    std::fputs("edgegrasp-calibrate: heights must be finite\n", stderr);
    return kUsage;
  }
  if (check->count() != 0) return run_check(check_path, pixel, height_mm, image_size);
  return run_fit(intrinsics_path, points_path, out_path, table_height_mm, description);
}

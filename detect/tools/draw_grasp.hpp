#pragma once
// Draws a grasp rectangle the way the source design does: red lines = the gripper's opening
// (the two sides along the opening direction), blue lines = the parallel plates. Works for any
// grasp type with cx, cy, width (opening), height (plate size) and angle (radians) fields.
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace edgegrasp::detect::tools {

template <class G>
void draw_grasp(cv::Mat& bgr, const G& g) {
  const auto angle = static_cast<double>(g.angle);
  const auto cx = static_cast<double>(g.cx), cy = static_cast<double>(g.cy);
  const double ux = std::cos(angle), uy = std::sin(angle);
  const double vx = -uy, vy = ux;
  const double hw = 0.5 * static_cast<double>(g.width), hh = 0.5 * static_cast<double>(g.height);
  auto pt = [&](double a, double b) {
    return cv::Point2d(cx + a * hw * ux + b * hh * vx, cy + a * hw * uy + b * hh * vy);
  };
  const cv::Point2d p0 = pt(-1, -1), p1 = pt(1, -1), p2 = pt(1, 1), p3 = pt(-1, 1);
  const cv::Scalar red(0, 0, 255), blue(255, 0, 0);  // BGR
  cv::line(bgr, p0, p1, red, 1, cv::LINE_AA);
  cv::line(bgr, p2, p3, red, 1, cv::LINE_AA);
  cv::line(bgr, p1, p2, blue, 2, cv::LINE_AA);
  cv::line(bgr, p3, p0, blue, 2, cv::LINE_AA);
}

}  // namespace edgegrasp::detect::tools

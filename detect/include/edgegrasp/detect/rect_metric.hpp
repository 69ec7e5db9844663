#pragma once
// The rectangle metric: a predicted grasp is correct when its angle is within 30 degrees of a
// ground-truth rectangle's (modulo 180 degrees) and the Jaccard index of the two rotated
// rectangles (exact polygon intersection) exceeds 0.25.
#include <functional>
#include <span>
#include <string_view>
#include <vector>

#include "edgegrasp/detect/grasp.hpp"

namespace edgegrasp::detect {

struct GroundTruth {
  float cx, cy, width, height, angle;
  int object_id;  // 1-based; Cornell images have one object (id 1)
};

struct MetricParams {
  float max_angle_deg = 30.0F;
  float min_jaccard = 0.25F;
};

// |a - b| modulo pi, in [0, pi/2].
float angle_distance(float a, float b);
// Jaccard index of two rotated rectangles.
float rect_jaccard(float cx1, float cy1, float w1, float h1, float a1, float cx2, float cy2,
                   float w2, float h2, float a2);
bool grasp_correct(const Grasp& g, std::span<const GroundTruth> truths, const MetricParams& m = {});

// Image-wise top-1: the highest-scoring grasp is correct (false when there is none).
bool image_top1_correct(std::span<const Grasp> grasps, std::span<const GroundTruth> truths,
                        const MetricParams& m = {});

// Image-wise top-k: any of the k highest-scoring grasps is correct.
bool image_topk_correct(std::span<const Grasp> grasps, std::span<const GroundTruth> truths, int k,
                        const MetricParams& m = {});

// Why an image's best grasp is wrong, checked in this order (the first that applies):
//   kNoGrasp       the detector returned nothing
//   kBackground    its centre is on no object (the table, a decal, the texture)
//   kWrongAngle    with a ground-truth rectangle's angle it would be correct (position and size
//                  are right, the orientation is not)
//   kSize          with a rectangle's width and height, at an angle within the limit, it would be
//                  correct (the opening or the plate size is off)
//   kWrongPosition everything else: on an object, but not where a grasp is
enum class Failure { kNone, kNoGrasp, kBackground, kWrongAngle, kSize, kWrongPosition };
std::string_view to_string(Failure f);
// `on_object(x, y)`: whether the pixel shows an annotated object (the scene's instance mask).
// Without one (empty function), a centre is on an object when it lies inside a ground-truth
// rectangle grown by half its size in each direction.
Failure classify_top1(std::span<const Grasp> grasps, std::span<const GroundTruth> truths,
                      const std::function<bool(float, float)>& on_object = {},
                      const MetricParams& m = {});

struct ObjectScore {
  int correct = 0;
  int objects = 0;
};
// OCID-style per object: each prediction belongs to the object of the nearest ground-truth
// centre; each annotated object's highest-scoring prediction must match one of its rectangles.
ObjectScore per_object_correct(std::span<const Grasp> grasps, std::span<const GroundTruth> truths,
                               const MetricParams& m = {});

}  // namespace edgegrasp::detect

#pragma once
// The rectangle metric: a predicted grasp is correct when its angle is within 30 degrees of a
// ground-truth rectangle's (modulo 180 degrees) and the Jaccard index of the two rotated
// rectangles (exact polygon intersection) exceeds 0.25.
#include <span>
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

struct ObjectScore {
  int correct = 0;
  int objects = 0;
};
// OCID-style per object: each prediction belongs to the object of the nearest ground-truth
// centre; each annotated object's highest-scoring prediction must match one of its rectangles.
ObjectScore per_object_correct(std::span<const Grasp> grasps, std::span<const GroundTruth> truths,
                               const MetricParams& m = {});

}  // namespace edgegrasp::detect

#include "edgegrasp/detect/two_stage.hpp"

#include <span>
#include <stdexcept>
#include <string>

#include "edgegrasp/detect/grasp_decoder.hpp"
#include "edgegrasp/detect/proposals.hpp"
#include "edgegrasp/detect/roi_align.hpp"

namespace edgegrasp::detect {
namespace {

// Image n's slice of a [N, ...] tensor.
std::span<const float> slice(const Tensor& t, std::int64_t n) {
  const auto per = t.size() / static_cast<std::size_t>(t.shape[0]);
  return {t.data.data() + static_cast<std::size_t>(n) * per, per};
}

// The wire grasp: the object box is the region proposal the grasp was refined from, and
// object_id that proposal's rank in this frame (proposals are in descending objectness).
protocol::Grasp to_wire(const Grasp& g, const Proposal& from, int rank) {
  protocol::Grasp w;
  w.cx = g.cx;
  w.cy = g.cy;
  w.width = g.width;
  w.height = g.height;
  w.angle = g.angle;
  w.score = g.score;
  w.object = {from.box.x1, from.box.y1, from.box.x2, from.box.y2};
  w.object_id = static_cast<std::uint16_t>(rank);
  return w;
}

}  // namespace

std::vector<std::vector<protocol::Grasp>> detect_two_stage(StageGraphs& graphs,
                                                           const DetectorParams& params,
                                                           const Tensor& images) {
  const auto n = images.shape.at(0);
  const auto image_h = static_cast<int>(images.shape.at(2));
  const auto image_w = static_cast<int>(images.shape.at(3));
  const auto stage1 = graphs.backbone(images);
  if (stage1.size() != 3) throw std::runtime_error("backbone graph must return 3 tensors");
  const auto& features = stage1[0];
  if (features.shape.size() != 4 || features.shape[0] != n || stage1[1].shape.at(0) != n ||
      stage1[2].shape.at(0) != n) {
    throw std::runtime_error("backbone output batch " + features.shape_string() +
                             " does not match the input's");
  }
  const auto channels = static_cast<int>(features.shape[1]);
  const auto feat_h = static_cast<int>(features.shape[2]);
  const auto feat_w = static_cast<int>(features.shape[3]);

  // Proposals and ROI Align per image, then one ROI head run over every image's ROIs.
  std::vector<std::vector<Proposal>> proposals(static_cast<std::size_t>(n));
  std::size_t total = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    proposals[static_cast<std::size_t>(i)] = make_proposals(
        params, slice(stage1[1], i), slice(stage1[2], i), feat_h, feat_w, image_h, image_w);
    total += proposals[static_cast<std::size_t>(i)].size();
  }
  std::vector<std::vector<protocol::Grasp>> out(static_cast<std::size_t>(n));
  if (total == 0) return out;
  const auto per_roi = roi_align_output_size(params, 1, channels);
  Tensor pooled({static_cast<std::int64_t>(total), channels, params.roi_size, params.roi_size});
  std::size_t at = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    const auto& props = proposals[static_cast<std::size_t>(i)];
    if (props.empty()) continue;
    std::vector<Box> rois;
    rois.reserve(props.size());
    for (const auto& p : props) rois.push_back(p.box);
    roi_align(params, {slice(features, i), channels, feat_h, feat_w}, rois,
              std::span<float>(pooled.data.data() + at * per_roi, rois.size() * per_roi));
    at += rois.size();
  }
  const auto head = graphs.roi_head(pooled);
  if (head.size() != 2 || head[0].shape.at(0) != static_cast<std::int64_t>(total)) {
    throw std::runtime_error("ROI head graph must return 2 tensors of one row per ROI");
  }
  const auto classes = static_cast<std::size_t>(params.num_classes());
  at = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    const auto& props = proposals[static_cast<std::size_t>(i)];
    if (props.empty()) continue;
    std::vector<int> from;
    const auto grasps = decode_grasps(
        params, props,
        std::span<const float>(head[0].data.data() + at * classes, props.size() * classes),
        std::span<const float>(head[1].data.data() + at * 4 * classes, props.size() * 4 * classes),
        image_h, image_w, &from);
    at += props.size();
    auto& wire = out[static_cast<std::size_t>(i)];
    for (std::size_t k = 0; k < grasps.size(); ++k) {
      wire.push_back(to_wire(grasps[k], props[static_cast<std::size_t>(from[k])], from[k]));
    }
  }
  return out;
}

}  // namespace edgegrasp::detect

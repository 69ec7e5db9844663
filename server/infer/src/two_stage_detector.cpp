#include "edgegrasp/server/infer/two_stage_detector.hpp"

#include <stdexcept>

#include "edgegrasp/server/detect/grasp_decoder.hpp"
#include "edgegrasp/server/detect/proposals.hpp"
#include "edgegrasp/server/detect/roi_align.hpp"

namespace edgegrasp::server::infer {
namespace {

// Image n's slice of a [N, ...] tensor.
std::span<const float> slice(const Tensor& t, std::int64_t n) {
  const auto per = t.size() / static_cast<std::size_t>(t.shape[0]);
  return {t.data.data() + static_cast<std::size_t>(n) * per, per};
}

// The wire grasp: the object box is the region proposal the grasp was refined from, and
// object_id that proposal's rank in this frame (proposals are in descending objectness).
protocol::Grasp to_wire(const detect::Grasp& g, const detect::Proposal& from, int rank) {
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

TwoStageDetector::TwoStageDetector(Backend& backend, detect::DetectorParams params)
    : backend_(backend), params_(std::move(params)) {
  if (!backend_.has(Graph::kBackbone) || !backend_.has(Graph::kRoiHead)) {
    throw std::runtime_error("detector needs the backbone and ROI head graphs loaded");
  }
}

std::vector<std::vector<protocol::Grasp>> TwoStageDetector::detect(const Tensor& images) {
  const auto n = images.shape.at(0);
  const auto image_h = static_cast<int>(images.shape.at(2));
  const auto image_w = static_cast<int>(images.shape.at(3));
  const auto stage1 = backend_.run(Graph::kBackbone, std::span<const Tensor>(&images, 1));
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
  std::vector<std::vector<detect::Proposal>> proposals(static_cast<std::size_t>(n));
  std::size_t total = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    proposals[static_cast<std::size_t>(i)] = detect::make_proposals(
        params_, slice(stage1[1], i), slice(stage1[2], i), feat_h, feat_w, image_h, image_w);
    total += proposals[static_cast<std::size_t>(i)].size();
  }
  std::vector<std::vector<protocol::Grasp>> out(static_cast<std::size_t>(n));
  if (total == 0) return out;
  const auto per_roi = detect::roi_align_output_size(params_, 1, channels);
  Tensor pooled({static_cast<std::int64_t>(total), channels, params_.roi_size, params_.roi_size});
  std::size_t at = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    const auto& props = proposals[static_cast<std::size_t>(i)];
    if (props.empty()) continue;
    std::vector<detect::Box> rois;
    rois.reserve(props.size());
    for (const auto& p : props) rois.push_back(p.box);
    detect::roi_align(params_, {slice(features, i), channels, feat_h, feat_w}, rois,
                      std::span<float>(pooled.data.data() + at * per_roi, rois.size() * per_roi));
    at += rois.size();
  }
  const auto head = backend_.run(Graph::kRoiHead, std::span<const Tensor>(&pooled, 1));
  if (head.size() != 2 || head[0].shape.at(0) != static_cast<std::int64_t>(total)) {
    throw std::runtime_error("ROI head graph must return 2 tensors of one row per ROI");
  }
  const auto classes = static_cast<std::size_t>(params_.num_classes());
  at = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    const auto& props = proposals[static_cast<std::size_t>(i)];
    if (props.empty()) continue;
    std::vector<int> from;
    const auto grasps = detect::decode_grasps(
        params_, props,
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

}  // namespace edgegrasp::server::infer

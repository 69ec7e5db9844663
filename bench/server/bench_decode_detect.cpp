// Server-side inference per frame at 320x240: rANS decode of a real latent (a sample scene encoded
// by the edge firmware's int8 encoder) -> the learned decoder -> the two-stage grasp detector (both
// graphs plus detect/'s proposals, ROI Align and grasp decoding), on each backend, batch 1
// and batch 4. items/s = frames/s. Ratios printed at the end, each against a baseline measured in
// this same run:
//   LibTorch vs OpenCV DNN (the benchmark that picks the server's default backend)
//   batch 4 vs batch 1 on LibTorch (what dynamic batching buys on this CPU)
//   decode+detect vs detect alone (the decoder's share)
// Codec v2 (models/codec_v2, operating point 1) beside v1: BM_*_V2 decode a v2 frame of the same
// scene, made by the edge's own v2 encoder (LatentEncoderV2), the way the server does (the bundle's
// integer hyper path, then models/codec_v2/decoder_1), then the same detector; its ratio is
// against v1 in this run. The target is decode + detect >= 27 frames/s at batch 1:
//   bench_decode_detect --benchmark_filter='BM_DecodeDetect_Torch(_V2)?/1/'
//     --benchmark_repetitions=3 --benchmark_report_aggregates_only=true   (one line)
// (with aggregates only, compare the medians' items_per_second: ratios need the single runs).
// Intra-op threads: EDGEGRASP_BENCH_THREADS (default 2, the target machine's cores). Detector:
// EDGEGRASP_BENCH_DETECTOR, an exported detector folder (default models/detector), for comparing
// backbones (the capacity study of models/detector/MODEL_CARD.md).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "../common/ratio_reporter.hpp"
#include "edgegrasp/detect/params.hpp"
#include "edgegrasp/edge_fw/codec/latent_coder.hpp"
#include "edgegrasp/edge_fw/codec/latent_encoder_v2.hpp"
#include "edgegrasp/edge_fw/codec/latent_frame.hpp"
#include "edgegrasp/int8/codec/codec_bundle.hpp"
#include "edgegrasp/int8/model/encoder.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"
#include "edgegrasp/server/infer/backend.hpp"
#include "edgegrasp/server/infer/codec_model.hpp"
#include "edgegrasp/server/infer/image_batch.hpp"
#include "edgegrasp/server/infer/latent_decoder.hpp"
#include "edgegrasp/server/infer/two_stage_detector.hpp"

namespace fs = std::filesystem;
namespace ei = edgegrasp::server::infer;
namespace ep = edgegrasp::protocol;
namespace efw = edgegrasp::edge_fw;

namespace {

const fs::path kSrc = EDGEGRASP_SOURCE_DIR;
const std::string kEgm = (kSrc / "models/codec/encoder_1.egm").string();
const std::string kEgc = (kSrc / "models/codec_v2/codec_1.egc").string();
constexpr int kH = 240, kW = 320;

int threads() {
  const char* env = std::getenv("EDGEGRASP_BENCH_THREADS");
  return env != nullptr ? std::atoi(env) : 2;
}

// demo/scenes/pcd0003r.png (a 5-object clutter scene), RGB.
cv::Mat sample_scene_rgb() {
  const cv::Mat bgr = cv::imread((kSrc / "demo/scenes/pcd0003r.png").string(), cv::IMREAD_COLOR);
  if (bgr.rows != kH || bgr.cols != kW) throw std::runtime_error("sample scene is not 320x240");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

// The v1 frame a robot sends for the sample scene.
ep::Frame sample_scene_frame() {
  auto loaded = edgegrasp::int8::model::load_model_file(kEgm);
  if (!loaded) throw std::runtime_error("model refused: " + loaded.error().describe());
  const cv::Mat rgb = sample_scene_rgb();
  auto enc = edgegrasp::int8::model::Encoder::create(*loaded, kH, kW,
                                                     edgegrasp::int8::kernels::best_isa());
  if (!enc) throw std::runtime_error("encoder: " + enc.error().describe());
  const auto latent = enc->run({rgb.data, static_cast<std::size_t>(kH * kW * 3)});
  if (!latent) throw std::runtime_error("encoder: " + latent.error().describe());
  std::vector<std::uint8_t> stream(efw::codec::max_bitstream_bytes(latent->size()));
  const auto r = efw::codec::encode_latent(*latent, loaded->tables, stream);
  if (r.error != edgegrasp::entropy::Error::kOk) throw std::runtime_error("entropy coding failed");
  return efw::codec::latent_frame(*loaded, enc->latent_shape(), kH, kW,
                                  std::span(stream).first(r.bytes));
}

// The v2 frame for the same scene: the edge's v2 encoder, FRAME fields as the edge app sets them
// (make_latent_encoder_v2: the bundle's encoder gives the latent shape and Δ).
ep::Frame sample_scene_frame_v2() {
  auto bundle = edgegrasp::int8::codec::load_codec_bundle_file(kEgc);
  if (!bundle) throw std::runtime_error("bundle refused: " + bundle.error().describe());
  const cv::Mat rgb = sample_scene_rgb();
  auto enc = efw::codec::LatentEncoderV2::create(*bundle, kH, kW);
  if (!enc) throw std::runtime_error("encoder v2: " + enc.error().describe());
  const auto data = enc->encode({rgb.data, static_cast<std::size_t>(kH * kW * 3)});
  if (!data) throw std::runtime_error("encoder v2: " + data.error().describe());
  return efw::codec::latent_frame(bundle->encoder, enc->latent_shape(), kH, kW, *data);
}

// One codec version's model file and decoder graph (without its extension).
struct CodecFiles {
  std::string model;
  std::string decoder;
  ep::Frame (*frame)();
};

CodecFiles codec_files(ei::CodecVersion v) {
  if (v == ei::CodecVersion::kV2) {
    return {kEgc, (kSrc / "models/codec_v2/decoder_1").string(), sample_scene_frame_v2};
  }
  return {kEgm, (kSrc / "models/codec/decoder_1").string(), sample_scene_frame};
}

std::string graph_ext(const std::string& kind) {
  return kind == "torch" ? ".pt" : ".onnx";
}

// One backend kind's decoder for one codec version, loaded once per process.
ei::Backend& decoder_backend(const std::string& kind, ei::CodecVersion v) {
  static std::map<std::pair<std::string, ei::CodecVersion>, std::unique_ptr<ei::Backend>> decoders;
  auto& d = decoders[{kind, v}];
  if (d) return *d;
  ei::BackendOptions dec;
  dec.kind = kind;
  dec.threads = threads();
  dec.graphs[static_cast<std::size_t>(ei::Graph::kDecoder)] = {
      codec_files(v).decoder + graph_ext(kind), {"latent"}, {"rgb"}};
  d = ei::make_backend(dec);
  return *d;
}

// One backend kind's detector, loaded once per process.
struct Stack {
  std::unique_ptr<ei::Backend> detector_backend;
  std::unique_ptr<ei::TwoStageDetector> detector;
};

Stack& stack(const std::string& kind) {
  static std::map<std::string, Stack> stacks;
  auto it = stacks.find(kind);
  if (it != stacks.end()) return it->second;
  const std::string ext = graph_ext(kind);
  Stack s;
  const char* detector_dir = std::getenv("EDGEGRASP_BENCH_DETECTOR");
  const fs::path dd = detector_dir != nullptr ? fs::path(detector_dir) : kSrc / "models/detector";
  ei::BackendOptions det;
  det.kind = kind;
  det.threads = threads();
  det.graphs[static_cast<std::size_t>(ei::Graph::kBackbone)] = {
      (dd / ("backbone_rpn" + ext)).string(), {"image"}, {"features", "rpn_logits", "rpn_deltas"}};
  det.graphs[static_cast<std::size_t>(ei::Graph::kRoiHead)] = {
      (dd / ("roi_head" + ext)).string(), {"pooled"}, {"cls_logits", "bbox_deltas"}};
  s.detector_backend = ei::make_backend(det);
  s.detector = std::make_unique<ei::TwoStageDetector>(
      *s.detector_backend, edgegrasp::detect::load_params(dd / "detector.cfg"));
  return stacks.emplace(kind, std::move(s)).first->second;
}

// decode_too: the whole server path from the bitstream; else the detector on the reconstruction.
void run(benchmark::State& state, const std::string& kind, bool decode_too,
         ei::CodecVersion version = ei::CodecVersion::kV1) {
  try {
    auto& s = stack(kind);
    const auto files = codec_files(version);
    const auto model = ei::load_codec_model(files.model);
    if (model.version != version)
      throw std::runtime_error(files.model + ": not codec " + ei::to_string(version));
    const auto frame = files.frame();
    const auto batch = static_cast<std::size_t>(state.range(0));
    const ei::LatentDecoder decoder(model, decoder_backend(kind, version));
    ei::Clock::duration entropy_time{}, graph_time{};  // the decoder's two parts, all frames
    std::size_t decoded_frames = 0;
    auto decode = [&] {
      const std::vector<const edgegrasp::protocol::Frame*> frames(batch, &frame);
      ei::LatentDecoder::Batch out;
      decoder.decode(frames, out);
      for (const auto& slot : out.slots) {
        if (slot.error) throw std::runtime_error(slot.error->what());
        entropy_time += slot.entropy_time;
      }
      graph_time += out.graph_time;
      decoded_frames += out.slots.size();
      std::vector<ei::ImageView> views;
      for (const auto& slot : out.slots) views.push_back(slot.image);
      return ei::Tensor(ei::ImageBatch(views).tensor());  // the crop, as the pipeline's
    };
    const ei::Tensor decoded = decode();
    // Warm-up, as the server's Pipeline::warm_up: LibTorch's profiling executor profiles a graph's
    // first run and optimizes on the second, so the first benchmark run would otherwise pay it.
    for (int i = 0; i < 3; ++i) s.detector->detect(decode_too ? decode() : decoded);
    entropy_time = graph_time = {};  // the warm-up's
    decoded_frames = 0;
    std::size_t grasps = 0;
    for (auto _ : state) {
      const auto out = s.detector->detect(decode_too ? decode() : decoded);
      grasps = out.at(0).size();
      benchmark::DoNotOptimize(grasps);
    }
    state.SetItemsProcessed(state.iterations() * state.range(0));
    state.counters["grasps"] = static_cast<double>(grasps);
    state.counters["latent_bytes"] = static_cast<double>(frame.data.size());
    if (decoded_frames > 0) {  // ms per frame: rANS (v2: with the hyper path) and decoder graph
      const auto ms = [&](ei::Clock::duration d) {
        return std::chrono::duration<double, std::milli>(d).count() /
               static_cast<double>(decoded_frames);
      };
      state.counters["entropy_ms"] = ms(entropy_time);
      state.counters["graph_ms"] = ms(graph_time);
    }
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

void BM_DecodeDetect_Torch(benchmark::State& s) {
  run(s, "torch", true);
}
void BM_DecodeDetect_OpenCV(benchmark::State& s) {
  run(s, "opencv", true);
}
void BM_Detect_Torch(benchmark::State& s) {
  run(s, "torch", false);
}
void BM_DecodeDetect_Torch_V2(benchmark::State& s) {
  run(s, "torch", true, ei::CodecVersion::kV2);
}
void BM_DecodeDetect_OpenCV_V2(benchmark::State& s) {
  run(s, "opencv", true, ei::CodecVersion::kV2);
}

}  // namespace

BENCHMARK(BM_DecodeDetect_Torch)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DecodeDetect_OpenCV)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Detect_Torch)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DecodeDetect_Torch_V2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DecodeDetect_OpenCV_V2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  edgegrasp::bench::RatioReporter reporter({
      {"BM_DecodeDetect_Torch/1", "BM_DecodeDetect_OpenCV/1"},
      {"BM_DecodeDetect_Torch/4", "BM_DecodeDetect_Torch/1"},
      {"BM_DecodeDetect_Torch/1", "BM_Detect_Torch/1"},
      {"BM_DecodeDetect_Torch_V2/1", "BM_DecodeDetect_Torch/1"},
      {"BM_DecodeDetect_OpenCV_V2/1", "BM_DecodeDetect_OpenCV/1"},
  });
  benchmark::RunSpecifiedBenchmarks(&reporter);
  return 0;
}

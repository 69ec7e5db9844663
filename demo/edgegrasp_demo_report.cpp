// edgegrasp-demo-report: the `make demo` verdict on an edgegrasp-edge run over the synthetic
// camera. The edge's JSON log names each frame's camera sequence number; the synthetic camera's
// frame n is the scene of seed (base seed + n), so this tool regenerates the scene, judges the
// grasp the edge executed (and the server's best) with the rectangle metric against the scene's
// ground truth, prints one line per frame and a summary, and draws each frame into --out
// (red = gripper opening, blue = plates; green label = correct, red label = wrong).
//
//   edgegrasp-demo-report --log build/demo/edge.jsonl --seed 4242 --objects 1-5 --out
//   build/demo/out
//
// Exit status: 0 when every frame was answered, 1 on a usage error, 2 when a frame was lost.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "draw_grasp.hpp"
#include "edgegrasp/detect/rect_metric.hpp"
#include "edgegrasp/sim/scene.hpp"

namespace fs = std::filesystem;
namespace det = edgegrasp::detect;
namespace scene = edgegrasp::sim;
using json = nlohmann::json;

namespace {

struct Options {
  std::string log, out, objects = "1-5";
  std::uint64_t seed = 4242;
  int width = 320, height = 240;
};

det::Grasp grasp_of(const json& px) {
  return {px.at("cx").get<float>(),
          px.at("cy").get<float>(),
          px.at("width").get<float>(),
          px.at("height").get<float>(),
          px.at("angle").get<float>(),
          px.at("score").get<float>(),
          0};
}

std::vector<det::GroundTruth> truths_of(const scene::Scene& s) {
  std::vector<det::GroundTruth> t;
  for (const auto& g : s.grasps) {
    t.push_back({static_cast<float>(g.centre.x), static_cast<float>(g.centre.y),
                 static_cast<float>(g.width), static_cast<float>(g.height),
                 static_cast<float>(g.angle), g.object_id});
  }
  return t;
}

int run(const Options& o) {
  std::ifstream in(o.log);
  if (!in) throw std::runtime_error("cannot read " + o.log);
  if (!o.out.empty()) fs::create_directories(o.out);
  scene::SceneConfig config;
  config.width = o.width;
  config.height = o.height;
  if (!scene::parse_object_range(o.objects, config)) {
    throw std::runtime_error("--objects wants A-B (e.g. 1-5), got '" + o.objects + "'");
  }

  int frames = 0, answered = 0, executed = 0, executed_correct = 0, best_correct = 0, lost = 0;
  std::map<std::string, int> by_option;
  double bytes = 0, latency = 0;
  json summary;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const json e = json::parse(line);
    const auto kind = e.at("event").get<std::string>();
    if (kind == "summary") summary = e;
    if (kind == "gripper") fmt::print("gripper: {}\n", e.at("backend").get<std::string>());
    if (kind == "disconnected" || kind == "connected" || kind == "server_error") {
      fmt::print("link: {}\n", line);
    }
    if (kind != "frame") continue;
    ++frames;
    const auto n = e.at("camera_seq").get<std::uint64_t>();
    const auto outcome = e.at("outcome").get<std::string>();
    const auto option = e.at("option").get<std::string>();
    if (!e.contains("seq")) {
      ++lost;
      fmt::print("frame {:3}  {:8}  {}\n", n, option, outcome);
      continue;
    }
    ++answered;
    ++by_option[option];
    bytes += e.at("bytes").get<double>();
    latency += e.value("total_ms", 0.0);
    const scene::Scene s = scene::generate_scene(config, o.seed + n);
    const auto truths = truths_of(s);
    std::string verdict = "no grasp executed (" + e.value("refusal", outcome) + ")";
    std::optional<det::Grasp> done;
    if (e.contains("grasp")) {
      done = grasp_of(e.at("grasp").at("px"));
      const bool ok = det::grasp_correct(*done, truths);
      if (outcome == "executed") {
        ++executed;
        executed_correct += ok ? 1 : 0;
      }
      verdict = fmt::format("{} {:.1f} mm at ({:.0f}, {:.0f}, {:.0f}) mm, yaw {:.0f} deg: {}",
                            outcome, e.at("grasp").at("opening_mm").get<double>(),
                            e.at("grasp").at("position_mm")[0].get<double>(),
                            e.at("grasp").at("position_mm")[1].get<double>(),
                            e.at("grasp").at("position_mm")[2].get<double>(),
                            e.at("grasp").at("yaw_deg").get<double>(), ok ? "correct" : "wrong");
    }
    if (e.contains("best_px")) {
      const det::Grasp best = grasp_of(e.at("best_px"));
      best_correct += det::grasp_correct(best, truths) ? 1 : 0;
    }
    fmt::print("frame {:3}  {:8}{}  {:6} B  {:6.1f} ms  {}\n", n, option,
               e.at("probe").get<bool>() ? " (probe)" : "", e.at("bytes").get<int>(),
               e.value("total_ms", 0.0), verdict);
    if (!o.out.empty()) {
      cv::Mat rgb(o.height, o.width, CV_8UC3, const_cast<std::uint8_t*>(s.image.rgb.data()));
      cv::Mat bgr;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      if (done) {
        det::tools::draw_grasp(bgr, *done);
        const bool ok = det::grasp_correct(*done, truths);
        cv::putText(bgr, ok ? "correct" : "wrong", {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                    ok ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
      }
      cv::putText(bgr, option, {4, o.height - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                  cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      const auto path = fs::path(o.out) / fmt::format("frame{:03}.png", n);
      if (!cv::imwrite(path.string(), bgr))
        throw std::runtime_error("cannot write " + path.string());
    }
  }
  const double a = std::max(answered, 1);
  fmt::print(
      "\nsummary: {} frames, {} answered, {} lost; mean {:.0f} B/frame, {:.1f} ms capture to "
      "grasp\n",
      frames, answered, lost, bytes / a, latency / a);
  for (const auto& [option, count] : by_option)
    fmt::print("  scheme {}: {} frames\n", option, count);
  fmt::print("  executed {} grasps, {} correct ({:.0f} %); server's best grasp correct on {}/{}\n",
             executed, executed_correct, executed > 0 ? 100.0 * executed_correct / executed : 0.0,
             best_correct, answered);
  if (!summary.is_null()) fmt::print("  edge summary: {}\n", summary.dump());
  return lost == 0 && answered > 0 ? 0 : 2;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"edgegrasp-demo-report: judge an edgegrasp-edge run on the synthetic camera"};
  app.add_option("--log", o.log, "the edge's JSON log")->required()->check(CLI::ExistingFile);
  app.add_option("--seed", o.seed, "the edge's --seed")->capture_default_str();
  app.add_option("--objects", o.objects, "the edge's --objects")->capture_default_str();
  app.add_option("--width", o.width)->capture_default_str();
  app.add_option("--height", o.height)->capture_default_str();
  app.add_option("--out", o.out, "write annotated frames here");
  CLI11_PARSE(app, argc, argv);
  try {
    return run(o);
  } catch (const std::exception& e) {
    fmt::print(stderr, "edgegrasp-demo-report: {}\n", e.what());
    return 2;
  }
}

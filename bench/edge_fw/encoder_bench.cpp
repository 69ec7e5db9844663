// bench_edge_encoder [--model=PATH] [google-benchmark flags]
//
// The same encoder network (default: models/golden/random_model.egm, the real architecture) run
// three ways on one thread, at 320×240 and 210×150:
//   Edgegrasp   our int8 firmware (edgegrasp::int8::model::GraphRunner, best Isa of this CPU)
//   Xnnpack     XNNPACK QC8 convolutions (per-channel, like ours) + QS8 adds over the same
//               weights and quantization. XNNPACK has no int8 LeakyReLU: its convs only clamp,
//               so it does slightly *less* work than we do (our LeakyReLU is fused in the requant).
//   OpenCvFloat OpenCV DNN (DNN_BACKEND_OPENCV, CPU) running the same layers in float32,
//               built with cv::dnn layers (no encoder ONNX is exported).
// All three also run on all threads ("/threads:all", N = std::thread::hardware_concurrency()):
// ours with an N-worker GraphRunner, XNNPACK with a pthreadpool of N, OpenCV with setNumThreads(N).
// After the runs it prints the ratios, MAC/s against this CPU's peak, the scaling table of ours
// (below) and a per-layer table (ours vs XNNPACK at 320×240).
//
// The scaling table (--scaling_rounds=N, default 25; 0 skips it): at both sizes, runners of 1, 2
// and 4 threads, each "shared" (always on the workers) and "as shipped" (the measured fallback
// runs the faster of the workers and one thread), run in interleaved rounds of 16 frames, so a
// change of load on a shared host hits every runner alike. Each figure is the median over the
// rounds of a round's wall time per frame (the runners in a new random order each round), with its
// speed-up over the 1-thread runner in the same rounds; for the fallback, the thread count it chose
// (the mode of most measured frames, with the share of frames on the workers); for the shared
// runners, also the calling thread's CPU time per frame (its share of the work plus its waits
// spinning; not the time it lost to other processes), which on a loaded host, where the wall-time
// figures measure the scheduler, says how evenly the work is split.
#include <benchmark/benchmark.h>
#include <pthreadpool.h>
#include <xnnpack.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "edgegrasp/int8/kernels/add.hpp"
#include "edgegrasp/int8/kernels/conv2d.hpp"
#include "edgegrasp/int8/model/graph_runner.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"
#include "vnni_peak.hpp"

namespace {

using namespace edgegrasp::int8;

std::string g_model_path = std::string(EDGEGRASP_SOURCE_DIR) + "/models/golden/random_model.egm";
std::unique_ptr<edgegrasp::int8::model::ModelFile> g_model;

struct Size {
  std::int32_t h, w;
};
constexpr Size kSizes[] = {{240, 320}, {150, 210}};  // 320×240 and 210×150 (W×H)

std::vector<std::uint8_t> test_image(Size s) {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(s.h * s.w * 3));
  for (std::size_t i = 0; i < rgb.size(); ++i)
    rgb[i] = static_cast<std::uint8_t>((i * 7 + i / 97) & 0xFF);
  return rgb;
}

double real_factor(std::int32_t m, std::int32_t s) {
  return std::ldexp(static_cast<double>(m), s - 31);
}

// ---------------------------------------------------------------- XNNPACK on the same graph
class XnnpackEncoder {
 public:
  XnnpackEncoder(const edgegrasp::int8::model::ModelFile& m,
                 const edgegrasp::int8::model::GraphRunner& plan, pthreadpool_t pool)
      : pool_(pool) {
    const auto& t = m.tensors;
    buffers_.resize(t.size());
    for (std::uint32_t i = 0; i < t.size(); ++i) {
      buffers_[i].resize(plan.tensor_shape(i).elements() + 64);  // XNNPACK may over-read
    }
    for (const auto& op : m.ops) {
      xnn_operator_t x = nullptr;
      if (const auto* c = std::get_if<edgegrasp::int8::model::ConvOp>(&op)) {
        const auto& p = c->params;
        const float in_s = t[c->in_tensor].scale, out_s = t[c->out_tensor].scale;
        std::vector<float> kscale(static_cast<std::size_t>(p.out_ch));
        for (std::size_t oc = 0; oc < kscale.size(); ++oc) {
          kscale[oc] = static_cast<float>(real_factor(c->multiplier[oc], c->shift[oc]) *
                                          static_cast<double>(out_s) / static_cast<double>(in_s));
        }
        check(xnn_create_convolution2d_nhwc_qc8(
                  static_cast<std::uint32_t>(p.pad_top), static_cast<std::uint32_t>(p.pad_right),
                  static_cast<std::uint32_t>(p.pad_bottom), static_cast<std::uint32_t>(p.pad_left),
                  static_cast<std::uint32_t>(p.k_h), static_cast<std::uint32_t>(p.k_w),
                  static_cast<std::uint32_t>(p.stride_h), static_cast<std::uint32_t>(p.stride_w), 1,
                  1, 1, static_cast<std::size_t>(p.in_ch), static_cast<std::size_t>(p.out_ch),
                  static_cast<std::size_t>(p.in_ch), static_cast<std::size_t>(p.out_ch),
                  static_cast<std::int8_t>(p.in_zp), in_s, kscale.data(), c->weights.data(),
                  c->bias.data(), static_cast<std::int8_t>(p.out_zp), out_s,
                  static_cast<std::int8_t>(p.act_min), static_cast<std::int8_t>(p.act_max), 0, &x),
              "create conv");
        const edgegrasp::int8::model::TensorShape in = plan.tensor_shape(c->in_tensor);
        check(xnn_setup_convolution2d_nhwc_qc8(
                  x, 1, static_cast<std::size_t>(in.h), static_cast<std::size_t>(in.w),
                  buffers_[c->in_tensor].data(), buffers_[c->out_tensor].data(), pool_),
              "setup conv");
      } else {
        const auto& a = std::get<edgegrasp::int8::model::AddOp>(op);
        check(xnn_create_add_nd_qs8(
                  static_cast<std::int8_t>(t[a.in1_tensor].zero_point), t[a.in1_tensor].scale,
                  static_cast<std::int8_t>(t[a.in2_tensor].zero_point), t[a.in2_tensor].scale,
                  static_cast<std::int8_t>(t[a.out_tensor].zero_point), t[a.out_tensor].scale,
                  static_cast<std::int8_t>(a.params.act_min),
                  static_cast<std::int8_t>(a.params.act_max), 0, &x),
              "create add");
        const edgegrasp::int8::model::TensorShape s = plan.tensor_shape(a.in1_tensor);
        const std::size_t shape[4] = {1, static_cast<std::size_t>(s.h),
                                      static_cast<std::size_t>(s.w), static_cast<std::size_t>(s.c)};
        check(xnn_setup_add_nd_qs8(x, 4, shape, 4, shape, buffers_[a.in1_tensor].data(),
                                   buffers_[a.in2_tensor].data(), buffers_[a.out_tensor].data(),
                                   pool_),
              "setup add");
      }
      ops_.push_back(x);
    }
    // Same input content as ours: the preprocessed image (pixel − 128).
    for (std::size_t i = 0; i < buffers_[0].size(); ++i) {
      buffers_[0][i] = static_cast<std::int8_t>((i * 7 + i / 97) & 0xFF);
    }
  }
  ~XnnpackEncoder() {
    for (auto* x : ops_) xnn_delete_operator(x);
  }
  XnnpackEncoder(const XnnpackEncoder&) = delete;
  XnnpackEncoder& operator=(const XnnpackEncoder&) = delete;
  void run() {
    for (auto* x : ops_) xnn_run_operator(x, pool_);
  }
  void run_op(std::size_t i) { xnn_run_operator(ops_[i], pool_); }

 private:
  static void check(xnn_status s, const char* what) {
    if (s != xnn_status_success) {
      std::fprintf(stderr, "XNNPACK %s failed: %d\n", what, static_cast<int>(s));
      std::exit(1);
    }
  }
  pthreadpool_t pool_;
  std::vector<std::vector<std::int8_t>> buffers_;
  std::vector<xnn_operator_t> ops_;
};

// ---------------------------------------------------------------- OpenCV DNN, float
cv::dnn::Net build_float_net(const edgegrasp::int8::model::ModelFile& m) {
  cv::dnn::Net net;
  std::vector<int> layer_of(m.tensors.size(), 0);  // tensor → the layer producing it (0 = input)
  int n = 0;
  for (const auto& op : m.ops) {
    const std::string name = "op" + std::to_string(n++);
    if (const auto* c = std::get_if<edgegrasp::int8::model::ConvOp>(&op)) {
      const auto& p = c->params;
      cv::dnn::LayerParams lp;
      lp.set("kernel_h", p.k_h);
      lp.set("kernel_w", p.k_w);
      lp.set("stride_h", p.stride_h);
      lp.set("stride_w", p.stride_w);
      lp.set("pad_t", p.pad_top);
      lp.set("pad_b", p.pad_bottom);
      lp.set("pad_l", p.pad_left);
      lp.set("pad_r", p.pad_right);
      lp.set("num_output", p.out_ch);
      lp.set("bias_term", true);
      const int wshape[4] = {p.out_ch, p.in_ch, p.k_h, p.k_w};
      cv::Mat w(4, wshape, CV_32F);
      auto* wf = w.ptr<float>();
      for (int oc = 0; oc < p.out_ch; ++oc)
        for (int ky = 0; ky < p.k_h; ++ky)
          for (int kx = 0; kx < p.k_w; ++kx)
            for (int ic = 0; ic < p.in_ch; ++ic)
              wf[((oc * p.in_ch + ic) * p.k_h + ky) * p.k_w + kx] =
                  c->weights[static_cast<std::size_t>(((oc * p.k_h + ky) * p.k_w + kx) * p.in_ch +
                                                      ic)] /
                  127.0f;
      cv::Mat b(1, p.out_ch, CV_32F);
      for (int oc = 0; oc < p.out_ch; ++oc)
        b.at<float>(0, oc) = static_cast<float>(c->bias[static_cast<std::size_t>(oc)]) * 1e-4f;
      lp.blobs = {w, b};
      int id = net.addLayer(name, "Convolution", lp);
      net.connect(layer_of[c->in_tensor], 0, id, 0);
      if (p.activation == edgegrasp::int8::kernels::Activation::kLeakyRelu ||
          p.activation == edgegrasp::int8::kernels::Activation::kRelu) {
        cv::dnn::LayerParams rp;
        rp.set("negative_slope", p.activation == edgegrasp::int8::kernels::Activation::kLeakyRelu
                                     ? c->leaky_alpha
                                     : 0.0f);
        const int r = net.addLayer(name + "_act", "ReLU", rp);
        net.connect(id, 0, r, 0);
        id = r;
      }
      layer_of[c->out_tensor] = id;
    } else {
      const auto& a = std::get<edgegrasp::int8::model::AddOp>(op);
      cv::dnn::LayerParams lp;
      lp.set("operation", "sum");
      int id = net.addLayer(name, "Eltwise", lp);
      net.connect(layer_of[a.in1_tensor], 0, id, 0);
      net.connect(layer_of[a.in2_tensor], 0, id, 1);
      if (a.params.out.neg_multiplier != a.params.out.multiplier ||
          a.params.out.neg_shift != a.params.out.shift) {
        cv::dnn::LayerParams rp;
        rp.set("negative_slope", a.leaky_alpha);
        const int r = net.addLayer(name + "_act", "ReLU", rp);
        net.connect(id, 0, r, 0);
        id = r;
      }
      layer_of[a.out_tensor] = id;
    }
  }
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  return net;
}

// ---------------------------------------------------------------- benchmarks
std::uint32_t all_threads() {
  return std::max(1u, std::thread::hardware_concurrency());
}

void BM_Edgegrasp(benchmark::State& state, int size, std::uint32_t threads, bool fallback = true,
                  bool fuse = true) {
  const Size s = kSizes[size];
  auto enc = edgegrasp::int8::model::GraphRunner::create(
      *g_model, s.h, s.w, edgegrasp::int8::kernels::best_isa(),
      {.threads = threads, .measured_fallback = fallback, .fuse_conv_add = fuse});
  if (!enc) {
    state.SkipWithError(enc.error().describe().c_str());
    return;
  }
  const auto rgb = test_image(s);
  // Warm-up, so the figure is the steady state: past the fallback's trial frames (0..7, half of
  // them on the workers whatever they cost), caches warm.
  for (int i = 0; i < 16; ++i) benchmark::DoNotOptimize(enc->run(rgb)->data());
  for (auto _ : state) benchmark::DoNotOptimize(enc->run(rgb)->data());
  state.counters["GMAC/s"] = benchmark::Counter(static_cast<double>(enc->macs()) * 1e-9,
                                                benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(std::string(edgegrasp::int8::kernels::isa_name(enc->isa())) + ", " +
                 std::to_string(enc->threads()) + " threads, " + std::to_string(enc->split_ops()) +
                 "/" + std::to_string(g_model->ops.size()) + " ops split, " +
                 std::to_string(enc->fused_ops()) + " conv+add fused" +
                 (threads > 1 && !enc->ran_on_workers() ? ", fell back to 1 thread" : ""));
}

void BM_Xnnpack(benchmark::State& state, int size, int all) {
  const Size s = kSizes[size];
  auto plan = edgegrasp::int8::model::GraphRunner::create(*g_model, s.h, s.w,
                                                          edgegrasp::int8::kernels::best_isa());
  pthreadpool_t pool = all ? pthreadpool_create(all_threads()) : nullptr;
  {
    XnnpackEncoder x(*g_model, *plan, pool);
    for (auto _ : state) x.run();
  }
  state.counters["GMAC/s"] = benchmark::Counter(static_cast<double>(plan->macs()) * 1e-9,
                                                benchmark::Counter::kIsIterationInvariantRate);
  if (pool != nullptr) pthreadpool_destroy(pool);
}

void BM_OpenCvFloat(benchmark::State& state, int size, int all) {
  const Size s = kSizes[size];
  auto plan = edgegrasp::int8::model::GraphRunner::create(*g_model, s.h, s.w,
                                                          edgegrasp::int8::kernels::best_isa());
  cv::setNumThreads(all ? static_cast<int>(all_threads()) : 1);
  cv::dnn::Net net = build_float_net(*g_model);
  const edgegrasp::int8::model::TensorShape in = plan->tensor_shape(0);
  const int shape[4] = {1, 3, in.h, in.w};
  cv::Mat blob(4, shape, CV_32F);
  cv::randu(blob, 0.0f, 1.0f);
  net.setInput(blob);
  cv::Mat out = net.forward();  // warm-up (and shape check)
  const edgegrasp::int8::model::TensorShape lat = plan->latent_shape();
  if (out.size[1] != lat.c || out.size[2] != lat.h || out.size[3] != lat.w) {
    state.SkipWithError("float net's output shape differs from the latent shape");
    return;
  }
  for (auto _ : state) {
    net.setInput(blob);
    out = net.forward();
    benchmark::DoNotOptimize(out.data);
  }
  state.counters["GMAC/s"] = benchmark::Counter(static_cast<double>(plan->macs()) * 1e-9,
                                                benchmark::Counter::kIsIterationInvariantRate);
  cv::setNumThreads(1);
}

// Collects each run's time per iteration so the ratios can be printed after the table.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (!r.error_occurred && r.run_type == Run::RT_Iteration) {
        // 1-thread runs: CPU time (this machine is shared; wall time includes waiting for a core).
        times[r.benchmark_name()] = r.benchmark_name().find("threads:all") != std::string::npos
                                        ? r.GetAdjustedRealTime()
                                        : r.GetAdjustedCPUTime();
        wall[r.benchmark_name()] = r.GetAdjustedRealTime();
        gmacs[r.benchmark_name()] =
            r.counters.count("GMAC/s") ? r.counters.at("GMAC/s").value : 0.0;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> times, wall, gmacs;
};

double best_of(int n, const std::function<void()>& f) {
  double best = 1e30;
  for (int i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(
        best,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

// Per layer at 320×240, one thread: each op alone, best of 15 runs.
void per_layer_table() {
  const Size s = kSizes[0];
  auto plan = edgegrasp::int8::model::GraphRunner::create(*g_model, s.h, s.w,
                                                          edgegrasp::int8::kernels::best_isa());
  XnnpackEncoder x(*g_model, *plan, nullptr);
  x.run();
  std::printf("\nper layer at %dx%d, 1 thread (best of 15), ours (%s) vs XNNPACK QC8/QS8:\n", s.w,
              s.h, std::string(edgegrasp::int8::kernels::isa_name(plan->isa())).c_str());
  std::printf("%-4s %-28s %10s %10s %8s %9s\n", "op", "layer", "ours ms", "xnn ms", "xnn/ours",
              "ours GMAC/s");
  const edgegrasp::int8::kernels::Isa isa = plan->isa();
  double sum_ours = 0, sum_xnn = 0;
  struct Fused {
    std::size_t conv;
    double conv_ms, fused_ms;
  };
  std::vector<Fused> fused_rows;
  std::vector<double> add_ms(g_model->ops.size(), 0.0);
  for (std::size_t i = 0; i < g_model->ops.size(); ++i) {
    char desc[64];
    double ours = 0, macs = 0;
    if (const auto* c = std::get_if<edgegrasp::int8::model::ConvOp>(&g_model->ops[i])) {
      edgegrasp::int8::kernels::Conv2dParams p = c->params;
      const edgegrasp::int8::model::TensorShape in = plan->tensor_shape(c->in_tensor);
      p.in_h = in.h;
      p.in_w = in.w;
      std::vector<std::byte> packed_v(edgegrasp::int8::kernels::conv2d_packed_bytes(p, isa) + 64);
      std::vector<std::byte> scratch_v(edgegrasp::int8::kernels::conv2d_scratch_bytes(p, isa) + 64);
      auto align = [](std::vector<std::byte>& v, std::size_t n) {
        void* ptr = v.data();
        std::size_t space = v.size();
        return std::span<std::byte>(static_cast<std::byte*>(std::align(64, n, ptr, space)), n);
      };
      auto packed = align(packed_v, edgegrasp::int8::kernels::conv2d_packed_bytes(p, isa));
      auto scratch = align(scratch_v, edgegrasp::int8::kernels::conv2d_scratch_bytes(p, isa));
      edgegrasp::int8::kernels::conv2d_pack(p, c->views(), isa, packed);
      std::vector<std::int8_t> input(edgegrasp::int8::kernels::conv2d_in_elements(p), 3),
          out(edgegrasp::int8::kernels::conv2d_out_elements(p));
      ours = best_of(
          15, [&] { edgegrasp::int8::kernels::conv2d(p, isa, packed, input, out, scratch); });
      // The conv with the next op's ADD fused (as the runner runs a conv that only it reads).
      const auto* next = i + 1 < g_model->ops.size()
                             ? std::get_if<edgegrasp::int8::model::AddOp>(&g_model->ops[i + 1])
                             : nullptr;
      if (next != nullptr &&
          (next->in1_tensor == c->out_tensor) != (next->in2_tensor == c->out_tensor)) {
        const edgegrasp::int8::kernels::FusedAdd fa{next->params,
                                                    next->in1_tensor == c->out_tensor};
        const std::vector<std::int8_t> other(out.size(), 2);
        const double fused = best_of(15, [&] {
          edgegrasp::int8::kernels::conv2d_add(p, isa, packed, input, fa, other, out, scratch);
        });
        fused_rows.push_back({i, ours, fused});
      }
      macs = static_cast<double>(edgegrasp::int8::kernels::conv2d_out_elements(p)) * p.k_h * p.k_w *
             p.in_ch;
      std::snprintf(desc, sizeof desc, "conv %dx%d/%d %d->%d @%dx%d", p.k_h, p.k_w, p.stride_h,
                    p.in_ch, p.out_ch, in.w, in.h);
    } else {
      const auto& a = std::get<edgegrasp::int8::model::AddOp>(g_model->ops[i]);
      const edgegrasp::int8::model::TensorShape sh = plan->tensor_shape(a.in1_tensor);
      std::vector<std::int8_t> x1(sh.elements(), 1), x2(sh.elements(), 2), out(sh.elements());
      ours = best_of(15, [&] { edgegrasp::int8::kernels::add(a.params, isa, x1, x2, out); });
      add_ms[i] = ours;
      std::snprintf(desc, sizeof desc, "add %d @%dx%d", sh.c, sh.w, sh.h);
    }
    const double xnn = best_of(15, [&] { x.run_op(i); });
    sum_ours += ours;
    sum_xnn += xnn;
    std::printf("%-4zu %-28s %10.3f %10.3f %8.2f %9.1f\n", i, desc, ours, xnn, xnn / ours,
                macs > 0 ? macs / ours * 1e-6 : 0.0);
  }
  std::printf("%-4s %-28s %10.3f %10.3f %8.2f\n", "sum", "", sum_ours, sum_xnn, sum_xnn / sum_ours);
  // The ADD's cost when fused: the fused pair's time less the conv's alone.
  for (const Fused& f : fused_rows) {
    const double add_fused = f.fused_ms - f.conv_ms, add_alone = add_ms[f.conv + 1];
    std::printf(
        "ops %zu+%zu fused: %.3f ms = conv %.3f + ADD %.3f ms (ADD alone %.3f ms, %.2fx; "
        "XNNPACK's ADD/ours fused = %.2f)\n",
        f.conv, f.conv + 1, f.fused_ms, f.conv_ms, add_fused, add_alone,
        add_fused > 0 ? add_alone / add_fused : 0.0,
        add_fused > 0 ? best_of(15, [&] { x.run_op(f.conv + 1); }) / add_fused : 0.0);
  }
}

// ---------------------------------------------------------------- scaling of ours
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

// See the file comment: 1, 2 and 4 threads, shared and as shipped, interleaved rounds.
void scaling_table(int rounds) {
  constexpr int kFramesPerRound = 16;
  struct Runner {
    const char* name;
    std::uint32_t threads;
    bool fallback;
  };
  constexpr std::array<Runner, 5> kRunners = {{{"1 thread", 1, true},
                                               {"2 shared", 2, false},
                                               {"2 as shipped", 2, true},
                                               {"4 shared", 4, false},
                                               {"4 as shipped", 4, true}}};
  std::printf(
      "\nscaling of ours (wall ms per frame, median of %d interleaved rounds of %d frames; "
      "speed-up over 1 thread in the same rounds; %u hardware threads here):\n",
      rounds, kFramesPerRound, all_threads());
  for (int size = 0; size < 2; ++size) {
    const Size s = kSizes[size];
    const auto rgb = test_image(s);
    std::vector<edgegrasp::int8::model::GraphRunner> runners;
    for (const Runner& r : kRunners) {
      auto enc = edgegrasp::int8::model::GraphRunner::create(
          *g_model, s.h, s.w, edgegrasp::int8::kernels::best_isa(),
          {.threads = r.threads, .measured_fallback = r.fallback});
      if (!enc) {
        std::printf("  %s refused: %s\n", r.name, enc.error().describe().c_str());
        return;
      }
      for (int i = 0; i < 2 * kFramesPerRound; ++i) benchmark::DoNotOptimize(enc->run(rgb)->data());
      runners.push_back(std::move(enc).value());  // warmed up; the fallback past its trial frames
    }
    std::vector<std::vector<double>> per_round(runners.size()), cpu_per_round(runners.size());
    std::vector<int> on_workers(runners.size(), 0);
    std::vector<std::size_t> order(runners.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::mt19937 shuffle_rng(7);
    for (int round = 0; round < rounds; ++round) {
      // A new order each round, so no runner always follows the same one.
      std::shuffle(order.begin(), order.end(), shuffle_rng);
      for (const std::size_t i : order) {
        const double cpu0 = thread_cpu_ms();
        const auto t0 = std::chrono::steady_clock::now();
        for (int f = 0; f < kFramesPerRound; ++f) {
          benchmark::DoNotOptimize(runners[i].run(rgb)->data());
          on_workers[i] += runners[i].ran_on_workers() ? 1 : 0;
        }
        cpu_per_round[i].push_back((thread_cpu_ms() - cpu0) / kFramesPerRound);
        per_round[i].push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count() /
            kFramesPerRound);
      }
    }
    const double t1 = median(per_round[0]), cpu1 = median(cpu_per_round[0]);
    std::printf("%dx%d (%u/%zu ops split on 2 threads, %u on 4): 1 thread %.3f", s.w, s.h,
                runners[1].split_ops(), g_model->ops.size(), runners[3].split_ops(), t1);
    for (std::size_t i = 1; i < runners.size(); ++i) {
      const double t = median(per_round[i]);
      std::printf(" | %s %.3f = %.2fx", kRunners[i].name, t, t1 / t);
      if (!kRunners[i].fallback) {
        const double cpu = median(cpu_per_round[i]);
        std::printf(" (calling thread's CPU %.3f = %.2fx less)", cpu, cpu1 / cpu);
      } else {
        const double share = static_cast<double>(on_workers[i]) / (rounds * kFramesPerRound);
        std::printf(" (chose %u, %.0f%% of frames on the workers)",
                    share > 0.5 ? kRunners[i].threads : 1u, 100.0 * share);
      }
    }
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  int scaling_rounds = 25;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--model=", 0) == 0) g_model_path = a.substr(8);
    if (a.rfind("--scaling_rounds=", 0) == 0) scaling_rounds = std::stoi(a.substr(17));
  }
  edgegrasp::int8::Result<edgegrasp::int8::model::ModelFile> r =
      edgegrasp::int8::model::load_model_file(g_model_path);
  if (!r) {
    std::fprintf(stderr, "model %s refused: %s\n", g_model_path.c_str(),
                 r.error().describe().c_str());
    return 1;
  }
  g_model = std::make_unique<edgegrasp::int8::model::ModelFile>(std::move(r).value());
  if (xnn_initialize(nullptr) != xnn_status_success) return 1;
  cv::setNumThreads(1);

  for (int size = 0; size < 2; ++size) {
    const std::string tag = std::to_string(kSizes[size].w) + "x" + std::to_string(kSizes[size].h);
    for (int all = 0; all < 2; ++all) {
      const std::string th = all ? "/threads:all" : "/threads:1";
      const std::uint32_t threads = all ? all_threads() : 1;
      auto* e = benchmark::RegisterBenchmark(
          ("Edgegrasp/" + tag + th).c_str(),
          [size, threads](benchmark::State& st) { BM_Edgegrasp(st, size, threads); });
      e->Unit(benchmark::kMillisecond);
      if (!all) {  // the fusion's effect: the same runner with every CONV2D and ADD apart
        auto* unfused = benchmark::RegisterBenchmark(
            ("Edgegrasp/" + tag + "/threads:1/unfused").c_str(),
            [size](benchmark::State& st) { BM_Edgegrasp(st, size, 1, true, false); });
        unfused->Unit(benchmark::kMillisecond);
      }
      auto* x = benchmark::RegisterBenchmark(
          ("Xnnpack/" + tag + th).c_str(),
          [size, all](benchmark::State& st) { BM_Xnnpack(st, size, all); });
      auto* o = benchmark::RegisterBenchmark(
          ("OpenCvFloat/" + tag + th).c_str(),
          [size, all](benchmark::State& st) { BM_OpenCvFloat(st, size, all); });
      x->Unit(benchmark::kMillisecond);
      o->Unit(benchmark::kMillisecond);
      if (all) {  // several threads: wall time is the figure (CPU time counts the main thread only)
        e->UseRealTime();
        x->UseRealTime();
        o->UseRealTime();
      }
    }
  }
  benchmark::Initialize(&argc, argv);
  RatioReporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);

  std::printf("\nmodel %s\n", g_model_path.c_str());
  for (int size = 0; size < 2; ++size) {
    const std::string tag = std::to_string(kSizes[size].w) + "x" + std::to_string(kSizes[size].h);
    const auto t = [&](const std::string& n, const char* th) {
      const auto it = rep.times.find(n + "/" + tag + th);
      return it == rep.times.end() ? 0.0 : it->second;
    };
    const double ours = t("Edgegrasp", "/threads:1"), xnn = t("Xnnpack", "/threads:1"),
                 cvf = t("OpenCvFloat", "/threads:1"),
                 unfused = t("Edgegrasp", "/threads:1/unfused");
    if (ours > 0 && unfused > 0) {
      std::printf("%s, 1 thread (CPU time): ours %.3f ms fused, %.3f ms unfused = %.3fx\n",
                  tag.c_str(), ours, unfused, unfused / ours);
    }
    if (ours > 0 && xnn > 0 && cvf > 0) {
      std::printf(
          "%s, 1 thread (CPU time): ours %.3f ms, XNNPACK %.3f ms, OpenCV float %.3f ms | "
          "OpenCV/ours = %.2fx (target >= 3) | XNNPACK/ours = %.2fx (target >= 0.7)\n",
          tag.c_str(), ours, xnn, cvf, cvf / ours, xnn / ours);
    }
    // UseRealTime() appends "/real_time" to the all-threads runs' names.
    const char* all = "/threads:all/real_time";
    const auto w1 = rep.wall.find("Edgegrasp/" + tag + "/threads:1");
    const double ours_1_wall = w1 == rep.wall.end() ? 0.0 : w1->second;
    const double ours_n = t("Edgegrasp", all), xnn_n = t("Xnnpack", all),
                 cvf_n = t("OpenCvFloat", all);
    if (ours_n > 0 && xnn_n > 0 && cvf_n > 0) {
      std::printf(
          "%s, all %u threads (wall time): ours %.3f ms, XNNPACK %.3f ms, OpenCV float %.3f ms | "
          "OpenCV/ours = %.2fx | XNNPACK/ours = %.2fx | ours 1-thread wall / all-threads wall = "
          "%.2fx\n",
          tag.c_str(), all_threads(), ours_n, xnn_n, cvf_n, cvf_n / ours_n, xnn_n / ours_n,
          ours_1_wall / ours_n);
    }
  }
  const auto it = rep.gmacs.find("Edgegrasp/320x240/threads:1");
  if (__builtin_cpu_supports("avx512vnni") != 0 && it != rep.gmacs.end()) {
    const double peak = edgegrasp::bench::vnni_peak_gmacs();
    std::printf(
        "ours at 320x240: %.1f GMAC/s = %.0f%% of this core's measured int8 peak of %.1f "
        "GMAC/s (a loop of independent vpdpbusd zmm, thread CPU time)\n",
        it->second, 100.0 * it->second / peak, peak);
  }
  if (scaling_rounds > 0) scaling_table(scaling_rounds);
  per_layer_table();
  xnn_deinitialize();
  return 0;
}

// Engine benchmark: prints, for the small and the paper config, the denoiser
// step time for 1/4/16/64 slots (x 3 guidance branches), FLOPs per step counted
// from the shapes and the achieved GFLOP/s next to a measured matrix-product
// peak, the condition-encoder cost, three batched branches vs three separate
// forwards, and time per edit for DDPM-300, DDIM-50 and DPM-Solver++-20.
// Random weights: speed does not depend on them.
//
//   engine_bench [--frames 120] [--configs small,paper|CONFIG.json,...] [--device cpu|cuda]
//                [--threads N (default: as the engine, 1 on the CPU)] [--full]   (--full: also run paper DDPM-300 end to end)
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <torch/torch.h>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_split.h"
#include "model/data/synth.h"
#include "model/engine/engine.h"
#include "model/motion/floor_contact.h"
#include "model/nn/edit_model.h"
#include "model/text/learned_text_encoder.h"

ABSL_FLAG(int, frames, 120, "source and target frames of every slot, in [2, 300]");
ABSL_FLAG(std::string, configs, "small,paper", "comma-separated presets (small, paper) or model config JSON files");
ABSL_FLAG(std::string, device, "cpu", "cpu or cuda");
ABSL_FLAG(int, threads, 0, "LibTorch intra-op threads (0 = as the engine: 1 on the CPU, one per core on CUDA)");
ABSL_FLAG(bool, full, false, "also run the paper config's DDPM-300 end to end");

namespace {

using namespace motionedit;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

void Sync(const torch::Device& d) {
  if (d.is_cuda()) torch::cuda::synchronize();
}

// Median time of `fn` over `reps` runs after one warm-up.
template <typename F>
double Time(const torch::Device& d, int reps, F fn) {
  fn();
  Sync(d);
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    auto start = Clock::now();
    fn();
    Sync(d);
    t.push_back(Seconds(start));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

std::shared_ptr<text::TextEncoderImpl> SmallVocabText(const nn::ModelConfig& c) {
  std::vector<std::string> words = {"raise", "your", "left", "arm", "higher", "walk", "faster"};
  std::vector<float> vec(words.size() * 100);
  for (size_t i = 0; i < vec.size(); ++i) vec[i] = static_cast<float>((i * 2654435761u % 1000) / 1000.0 - 0.5);
  auto table = text::WordVectorTable::FromVectors(words, vec, 100);
  text::TextEncoderConfig tc = c.text;
  tc.kind = "learned";
  if (tc.width <= 0) tc.width = c.d_model;
  return std::make_shared<text::LearnedTextEncoderImpl>(tc, *table);
}

// Multiply-adds x2 of one DiT forward over `rows` sequences of length L.
double DenoiserFlops(const nn::ModelConfig& c, int64_t rows, int64_t lc, int64_t nt) {
  const double d = c.d_model, l = static_cast<double>(lc + 1 + nt);
  const double ff = static_cast<double>(c.ff_mult) * d;
  const double per_layer = 2 * (4 * l * d * d + 2 * l * l * d + 2 * l * d * ff) + 2 * 6 * d * d;
  const double io = 2 * (nt * 207 * d) * 2 + 2 * (2 * d * d) /*t-embed*/;
  return rows * (c.dit_layers * per_layer + io);
}

double PeakGflops(const torch::Device& d) {
  auto a = torch::randn({1024, 1024}, torch::TensorOptions().device(d));
  auto b = torch::randn({1024, 1024}, torch::TensorOptions().device(d));
  const double t = Time(d, 10, [&] { auto c = torch::mm(a, b); });
  return 2.0 * 1024 * 1024 * 1024 / t / 1e9;
}

void BenchConfig(const std::string& preset, int frames, const torch::Device& device, double peak, bool full) {
  // A preset name, or a model config JSON file (docs/model.md).
  auto loaded = preset.size() > 5 && preset.substr(preset.size() - 5) == ".json" ? nn::LoadModelConfig(preset)
                                                                                : nn::PresetConfig(preset);
  if (!loaded.ok()) {
    std::fprintf(stderr, "engine_bench: error: %s\n", std::string(loaded.status().message()).c_str());
    std::exit(1);
  }
  nn::ModelConfig c = *loaded;
  c.text.kind = "learned";
  c.text.width = std::min(c.d_model, 256);
  c.dropout = 0;
  auto model = *nn::MakeEditModel(c, SmallVocabText(c));
  model->to(device);
  model->eval();
  torch::NoGradGuard no_grad;
  std::printf("\n== config %s: %s, D=%d, heads=%d, encoder %d+%d layers, DiT %d layers, %d+%d frames ==\n",
              preset.c_str(), c.architecture.c_str(), c.d_model, c.heads, c.time_layers, c.joint_layers, c.dit_layers,
              frames, frames);
  auto opts = torch::TensorOptions().device(device);
  // Condition encoder cost (once per request: m and tm rows together).
  auto src = torch::randn({2, frames, 207}, opts);
  auto smask = torch::ones({2, frames}, opts.dtype(torch::kBool));
  auto text = *model->EncodeText({"raise your left arm higher", "raise your left arm higher"});
  const double t_text = Time(device, 5, [&] { auto t = *model->EncodeText({"raise your left arm higher"}); });
  const double t_cond = Time(device, 5, [&] { model->EncodeCondition(src, smask, text); });
  std::printf("condition encoder (text + f(S,c), 2 rows, once per request): %.2f ms (text alone %.2f ms)\n",
              t_cond * 1e3, t_text * 1e3);
  auto cond1 = model->EncodeCondition(src.narrow(0, 0, 1), smask.narrow(0, 0, 1), text.narrow(0, 0, 1));
  std::printf("%-8s %12s %14s %12s %10s %8s\n", "slots", "step ms", "ms/slot-step", "GFLOP/step", "GFLOP/s", "of peak");
  for (int slots : {1, 4, 16, 64}) {
    const int64_t rows = 3 * slots;
    auto x = torch::randn({rows, frames, 207}, opts);
    auto mask = torch::ones({rows, frames}, opts.dtype(torch::kBool));
    auto t = torch::randint(1, c.timesteps, {rows}, opts.dtype(torch::kLong));
    auto cond = cond1.Select(torch::zeros({rows}, opts.dtype(torch::kLong)));
    const int reps = slots >= 16 ? 1 : 5;
    const double sec = Time(device, reps, [&] { model->Denoise(x, mask, t, cond); });
    const double flops = DenoiserFlops(c, rows, frames, frames);
    std::printf("%-8d %12.2f %14.2f %12.2f %10.1f %7.0f%%\n", slots, sec * 1e3, sec * 1e3 / slots, flops / 1e9,
                flops / sec / 1e9, 100.0 * flops / sec / 1e9 / peak);
  }
  // Three branches as one batched forward vs three separate forwards (4 slots).
  {
    const int slots = 4;
    auto x = torch::randn({slots, frames, 207}, opts);
    auto mask = torch::ones({slots, frames}, opts.dtype(torch::kBool));
    auto t = torch::randint(1, c.timesteps, {slots}, opts.dtype(torch::kLong));
    auto cond = cond1.Select(torch::zeros({slots}, opts.dtype(torch::kLong)));
    auto x3 = torch::cat({x, x, x}), m3 = torch::cat({mask, mask, mask}), t3 = torch::cat({t, t, t});
    auto c3 = cond1.Select(torch::zeros({3 * slots}, opts.dtype(torch::kLong)));
    const double batched = Time(device, 5, [&] { model->Denoise(x3, m3, t3, c3); });
    const double separate = Time(device, 5, [&] {
      for (int k = 0; k < 3; ++k) model->Denoise(x, mask, t, cond);
    });
    std::printf("3 branches x 4 slots: one batched forward %.2f ms, three separate forwards %.2f ms (%.2fx)\n",
                batched * 1e3, separate * 1e3, separate / batched);
  }
  // Whole edits through the engine.
  nn::Checkpoint ck;
  ck.config = c;
  ck.model = model;
  for (int d = 0; d < 207; ++d) ck.stats.mean[d] = 0, ck.stats.std[d] = 1, ck.stats.raw_std[d] = 1;
  engine::EngineOptions eo;
  eo.device = device.is_cuda() ? "cuda" : "cpu";
  eo.threads = at::get_num_threads();  // keep the bench's thread count
  auto eng = *engine::Engine::Create(ck, eo);
  data::SynthOptions so;
  so.compute_softdtw = false;
  // A source of exactly `frames` frames (the first generated one that long, cut).
  motion::Features source;
  for (int i = 0; source.num_frames < frames && i < 1000; ++i) source = data::GenerateTriplet(so, i)->source;
  source.num_frames = std::min(source.num_frames, frames);
  source.data.resize(static_cast<size_t>(source.num_frames) * 207);
  std::printf("edits: %d source frames -> %d target frames; guidance 2:2 runs u/m/tm (u rows as their own "
              "forward), 1:1 the tm row alone\n",
              source.num_frames, frames);
  for (auto [sampler, steps] : {std::pair<const char*, int>{"dpmpp2m", 20}, {"ddim", 50}, {"ddpm", 300}}) {
    const bool estimate = !full && c.d_model >= 512 && steps == 300;
    double sec[2] = {0, 0};
    for (int g = 0; g < 2; ++g) {
      engine::EditRequest r;
      r.id = "bench";
      r.source = source;
      r.target_frames = frames;
      r.instruction = "raise your left arm higher";
      r.sampler = sampler;
      r.steps = estimate ? 20 : steps;
      r.guidance_text = r.guidance_motion = g == 0 ? 2.0 : 1.0;
      auto start = Clock::now();
      if (!eng->Add(r).ok()) continue;
      while (eng->active() > 0) eng->Step();
      Sync(device);
      sec[g] = Seconds(start);
      if (estimate) sec[g] = sec[g] / 20 * 300;
    }
    std::printf("one edit, %s-%d: %.2f s with guidance 2:2, %.2f s with 1:1 (%.2fx)%s\n", sampler, steps, sec[0],
                sec[1], sec[1] > 0 ? sec[0] / sec[1] : 0.0, estimate ? " (estimated from 20 steps)" : "");
  }
  // What finishing an edit adds (EngineOptions::anchor_to_floor): the
  // source's floor and re-anchoring the edit, once per edit.
  {
    constexpr int kReps = 20;
    auto start = Clock::now();
    for (int i = 0; i < kReps; ++i) {
      motion::Features edit = source;
      auto floor = motion::FloorHeight(source);
      if (floor.ok() && *floor) (void)motion::AnchorToFloor(&edit, **floor);
    }
    std::printf("floor re-anchoring of a finished edit: %.2f ms (once per edit, not per step)\n",
                Seconds(start) / kReps * 1e3);
  }
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "engine_bench [--frames 120] [--configs small,paper|CONFIG.json,...] [--device cpu|cuda] [--threads N] [--full]");
  const std::vector<char*> rest = absl::ParseCommandLine(argc, argv);
  if (rest.size() > 1) {
    std::fprintf(stderr, "engine_bench: error: unknown argument '%s'\n", rest[1]);
    return 2;
  }
  const int frames = absl::GetFlag(FLAGS_frames), threads = absl::GetFlag(FLAGS_threads);
  const std::string configs = absl::GetFlag(FLAGS_configs), device_name = absl::GetFlag(FLAGS_device);
  const bool full = absl::GetFlag(FLAGS_full);
  if (device_name != "cpu" && device_name != "cuda") {
    std::fprintf(stderr, "engine_bench: error: --device must be cpu or cuda\n");
    return 2;
  }
  if (frames < 2 || frames > 300) {
    std::fprintf(stderr, "engine_bench: error: --frames must be in [2, 300]\n");
    return 2;
  }
  torch::Device device(device_name == "cuda" ? torch::kCUDA : torch::kCPU);
  // Default: the engine's automatic choice (1 LibTorch thread on the CPU).
  at::set_num_threads(threads > 0 ? threads
                      : device.is_cuda() ? static_cast<int>(std::thread::hardware_concurrency()) : 1);
  if (device.is_cuda() && !torch::cuda::is_available()) {
    std::fprintf(stderr, "engine_bench: error: no CUDA device\n");
    return 1;
  }
  const double peak = PeakGflops(device);
  std::printf("device %s, %d intra-op threads; measured 1024^2 matmul peak: %.1f GFLOP/s\n", device_name.c_str(),
              at::get_num_threads(), peak);
  for (const auto& name : absl::StrSplit(configs, ',')) BenchConfig(std::string(name), frames, device, peak, full);
  return 0;
}

// Engine benchmark: prints, for the small and the paper config, the denoiser
// step time for 1/4/16/64 slots (x 3 guidance branches), FLOPs per step counted
// from the shapes and the achieved GFLOP/s next to a measured matrix-product
// peak, the condition-encoder cost, three batched branches vs three separate
// forwards, and time per edit for DDPM-300, DDIM-50 and DPM-Solver++-20.
// Random weights: speed does not depend on them.
//
//   engine_bench [--frames 120] [--configs small,paper|CONFIG.json,...] [--device cpu|cuda]
//                [--threads N (default: as the engine, 1 on the CPU)] [--full]   (--full: also run paper DDPM-300 end to end)
//                [--engine_only] [--profile] [--chunk_rows K]
// The engine-step tables run Engine::Step itself: one padded batch (the CUDA
// path, and the CPU's before its chunks), then the CPU chunks on one worker
// and on one per core, with ratio columns against 1 slot, the peak, one batch
// and one worker; --profile adds each op's self time in one step.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_split.h"
#include "model/data/synth.h"
#include "model/engine/engine.h"
#include "model/engine/worker_pool.h"
#include "model/motion/floor_contact.h"
#include "model/nn/edit_model.h"
#include "model/text/learned_text_encoder.h"
#include "nlohmann/json.hpp"

ABSL_FLAG(int, frames, 120, "source and target frames of every slot, in [2, 300]");
ABSL_FLAG(std::string, configs, "small,paper", "comma-separated presets (small, paper) or model config JSON files");
ABSL_FLAG(std::string, device, "cpu", "cpu or cuda");
ABSL_FLAG(int, chunk_rows, 0, "the engine's CPU chunk size in rows (0 = automatic, denoise_plan.h)");
ABSL_FLAG(bool, engine_only, false, "only the engine-step tables (skip the raw denoiser table and the edits)");
ABSL_FLAG(bool, profile, false, "also print a per-op profile of one engine step at 1/4/16/64 slots");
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
  double per_layer = 2 * (4 * l * d * d + 2 * l * l * d + 2 * l * d * ff) + 2 * 6 * d * d;
  if (c.word_attention) {  // q and out over the sequence, k and v over the padded words, the scores
    const double lw = c.text.max_tokens + 1;
    per_layer += 2 * (2 * l * d * d + 2 * lw * d * d + 2 * l * lw * d);
  }
  const double io = 2 * (nt * 207 * d) * 2 + 2 * (2 * d * d) /*t-embed*/;
  return rows * (c.dit_layers * per_layer + io);
}

// The best of a 1024^2 product and a cache-resident one of the denoiser's
// shapes (256 x 128 by 128 x 512), GFLOP/s.
double PeakGflops(const torch::Device& d) {
  double best = 0;
  for (auto [m, k, n] : {std::tuple<int, int, int>{1024, 1024, 1024}, {256, 128, 512}}) {
    auto a = torch::randn({m, k}, torch::TensorOptions().device(d));
    auto b = torch::randn({k, n}, torch::TensorOptions().device(d));
    const double t = Time(d, 20, [&] { auto c = torch::mm(a, b); });
    best = std::max(best, 2.0 * m * k * n / t / 1e9);
  }
  return best;
}

// `slots` requests at guidance 2:2 (u, m and tm rows) in an engine, stepping
// without finishing (DDPM-1000 is never reached).
void FillEngine(engine::Engine& eng, const motion::Features& source, int frames, int slots) {
  for (int i = 0; i < slots; ++i) {
    engine::EditRequest r;
    r.id = "slot" + std::to_string(i);
    r.source = source;
    r.target_frames = frames;
    r.instruction = "raise your left arm higher";
    r.sampler = "ddpm";
    r.steps = std::min(300, eng.limits().max_steps);
    r.guidance_text = r.guidance_motion = 2.0;
    r.seed = static_cast<uint64_t>(i + 1);
    if (!eng.Add(r).ok()) std::exit(1);
  }
}

// Self time per op name of one profiled call (a chrome trace written by
// LibTorch's profiler), children's time subtracted from their parents'.
std::map<std::string, double> ProfileSelfMs(const std::function<void()>& fn) {
  const std::string path = "/tmp/engine_bench_profile_" + std::to_string(::getpid()) + ".json";
  {
    torch::autograd::profiler::RecordProfile guard(path);
    fn();
  }
  std::ifstream in(path);
  nlohmann::json trace = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  std::remove(path.c_str());
  const nlohmann::json& events = trace.is_object() ? trace["traceEvents"] : trace;
  struct Ev { double ts, dur; std::string name; int64_t tid; };
  std::vector<Ev> evs;
  for (const auto& e : events)
    if (e.is_object() && e.value("ph", "") == "X")
      evs.push_back({e.value("ts", 0.0), e.value("dur", 0.0), e.value("name", "?"),
                     e.contains("tid") && e["tid"].is_number() ? e["tid"].get<int64_t>() : 0});
  std::sort(evs.begin(), evs.end(), [](const Ev& a, const Ev& b) {
    return a.tid != b.tid ? a.tid < b.tid : a.ts != b.ts ? a.ts < b.ts : a.dur > b.dur;
  });
  std::map<std::string, double> self;
  std::vector<std::pair<double, size_t>> stack;  // (end, event)
  std::vector<double> child(evs.size(), 0);
  for (size_t i = 0; i < evs.size(); ++i) {
    while (!stack.empty() && (evs[stack.back().second].tid != evs[i].tid || stack.back().first <= evs[i].ts)) {
      stack.pop_back();
    }
    if (!stack.empty()) child[stack.back().second] += evs[i].dur;
    stack.push_back({evs[i].ts + evs[i].dur, i});
  }
  for (size_t i = 0; i < evs.size(); ++i) self[evs[i].name] += std::max(0.0, evs[i].dur - child[i]) / 1e3;
  return self;
}

// The engine's serving path: Step() with `slots` active requests, for one
// and for `cores` CPU workers, against the 1-slot figure and the peak.
void BenchEngineSteps(const nn::Checkpoint& ck, const motion::Features& source, int frames,
                      const torch::Device& device, double peak1, bool profile) {
  const nn::ModelConfig& c = ck.config;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::printf("engine steps (Engine::Step, guidance 2:2: u, m, tm rows a slot, %d+%d frames)%s\n", frames, frames,
              device.is_cuda() ? "" : "; CPU chunks (denoise_plan.h), BLAS on one thread a worker");
  // workers 0: the step as one padded batch (what the CPU ran before the chunks; CUDA's path).
  std::vector<int> worker_counts = {0};
  if (!device.is_cuda()) worker_counts.push_back(1);
  if (!device.is_cuda() && cores > 1) worker_counts.push_back(cores);
  std::map<std::pair<int, int>, double> ms;
  for (int workers : worker_counts) {
    engine::EngineOptions eo;
    eo.device = device.is_cuda() ? "cuda" : "cpu";
    eo.threads = at::get_num_threads();
    eo.cpu_workers = workers;
    eo.cpu_chunks = workers > 0;
    eo.chunk_rows = absl::GetFlag(FLAGS_chunk_rows);
    if (workers == 0) std::printf("one padded batch a step (before the CPU chunks):\n");
    else std::printf("CPU chunks, %d worker%s:\n", workers, workers > 1 ? "s" : "");
    std::printf("%-8s %12s %14s %10s %10s %8s%s\n", "slots", "step ms", "ms/slot-step", "x 1 slot", "GFLOP/s",
                "of peak", workers > 1 ? "   slot-steps/s vs 1 worker" : workers == 1 ? "   speed vs one batch" : "");
    for (int slots : {1, 4, 16, 64}) {
      auto eng = *engine::Engine::Create(ck, eo);
      FillEngine(*eng, source, frames, slots);
      const int reps = slots >= 16 ? 3 : 7;
      const double sec = Time(device, reps, [&] { eng->Step(); });
      ms[{workers, slots}] = sec * 1e3;
      // Useful work: m and tm rows over the source's tokens, u rows over the one null token.
      const int64_t lc = frames;
      const double flops = DenoiserFlops(c, 2 * slots, lc, frames) + DenoiserFlops(c, slots, 1, frames);
      const double per_slot = sec * 1e3 / slots, one = ms[{workers, 1}];
      std::printf("%-8d %12.2f %14.2f %9.2fx %10.1f %7.0f%%", slots, sec * 1e3, per_slot, per_slot / one,
                  flops / sec / 1e9, 100.0 * flops / sec / 1e9 / peak1);
      if (workers > 1) std::printf("   %.2fx", ms[{1, slots}] / (sec * 1e3));
      if (workers == 1) std::printf("   %.2fx", ms[{0, slots}] / (sec * 1e3));
      std::printf("\n");
      if (profile && workers <= 1) {
        const std::map<std::string, double> self = ProfileSelfMs([&] { eng->Step(); });
        double total = 0;
        for (const auto& [name, t] : self) total += t;
        std::vector<std::pair<double, std::string>> top;
        for (const auto& [name, t] : self) top.push_back({t, name});
        std::sort(top.rbegin(), top.rend());
        std::printf("    profile (self time of one step, %.1f ms in ops):", total);
        for (size_t i = 0; i < top.size() && i < 10; ++i)
          std::printf("%s %s %.1f ms (%.0f%%)", i ? "," : "", top[i].second.c_str(), top[i].first,
                      100 * top[i].first / total);
        std::printf("\n");
      }
    }
  }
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
  std::printf("\n== config %s: %s, D=%d, heads=%d, encoder %d+%d layers, DiT %d layers%s, %d+%d frames ==\n",
              preset.c_str(), nn::ArchitectureName(c.architecture), c.d_model, c.heads, c.time_layers, c.joint_layers, c.dit_layers,
              c.word_attention ? " with word attention" : "", frames, frames);
  auto opts = torch::TensorOptions().device(device);
  // Condition encoder cost (once per request: m and tm rows together).
  auto src = torch::randn({2, frames, 207}, opts);
  auto smask = torch::ones({2, frames}, opts.dtype(torch::kBool));
  // The states form: pooled vectors, and the word states a word-attention config reads.
  auto text = *model->EncodeTextStates({"raise your left arm higher", "raise your left arm higher"});
  const double t_text = Time(device, 5, [&] { auto t = *model->EncodeTextStates({"raise your left arm higher"}); });
  const double t_cond = Time(device, 5, [&] { model->EncodeCondition(src, smask, text); });
  std::printf("condition encoder (text + f(S,c), 2 rows, once per request): %.2f ms (text alone %.2f ms)\n",
              t_cond * 1e3, t_text * 1e3);
  text::TextStates text1{text.pooled.narrow(0, 0, 1), text.words.narrow(0, 0, 1), text.mask.narrow(0, 0, 1)};
  auto cond1 = model->EncodeCondition(src.narrow(0, 0, 1), smask.narrow(0, 0, 1), text1);
  const bool engine_only = absl::GetFlag(FLAGS_engine_only);
  if (!engine_only)
    std::printf("raw denoiser, one forward over every row (u rows at the source's length):\n%-8s %12s %14s %12s %10s %8s\n",
                "slots", "step ms", "ms/slot-step", "GFLOP/step", "GFLOP/s", "of peak");
  for (int slots : {1, 4, 16, 64}) {
    if (engine_only) break;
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
  if (!engine_only) {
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
  BenchEngineSteps(ck, source, frames, device, peak, absl::GetFlag(FLAGS_profile));
  if (engine_only) return;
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
  // The peak of one core: the engine's CPU workers each run BLAS on one thread.
  const bool blas1 = !device.is_cuda() && engine::SetBlasThreads(1);
  const double peak = PeakGflops(device);
  std::printf("device %s, %d intra-op threads; measured matmul peak (best of 1024^2 and 256x128x512): %.1f GFLOP/s%s\n", device_name.c_str(),
              at::get_num_threads(), peak, blas1 ? " (BLAS on one thread)" : "");
  for (const auto& name : absl::StrSplit(configs, ',')) BenchConfig(std::string(name), frames, device, peak, full);
  return 0;
}

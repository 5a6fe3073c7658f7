#include "model/tools/train_command.h"

#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string>

#include "absl/flags/declare.h"
#include "absl/flags/flag.h"
#include "absl/strings/str_format.h"
#include "model/tools/progress_bar.h"
#include "model/train/trainer.h"

ABSL_DECLARE_FLAG(std::string, out);
ABSL_DECLARE_FLAG(int, threads);
ABSL_DECLARE_FLAG(bool, progress);

ABSL_FLAG(std::string, config, "", "train: the training config (JSON)");
ABSL_FLAG(bool, resume, false, "train: continue the run in --out from its last checkpoint");
ABSL_FLAG(int64_t, steps, -1, "train: total optimizer steps (overrides the config; -1 = config)");
ABSL_FLAG(int, batch_size, 0, "train: batch size (overrides the config; 0 = config)");
ABSL_FLAG(std::string, device, "", "train: cpu or cuda (overrides the config)");
ABSL_FLAG(double, lr, 0.0, "train: AdamW learning rate (overrides the config; 0 = config)");
ABSL_FLAG(int64_t, checkpoint_every, 0, "train: checkpoint every N steps (overrides the config; 0 = config)");
ABSL_FLAG(int64_t, log_every, 0, "train: log every N steps (overrides the config; 0 = config)");
ABSL_FLAG(std::string, dataset, "", "train: dataset directory (overrides the config)");
ABSL_FLAG(std::string, init_from, "", "train: start a new run from this checkpoint's weights (overrides the config)");

namespace motionedit::tools {
namespace {

// The first SIGINT or SIGTERM asks the trainer to checkpoint after the step
// in flight and stop. A repeat within kRepeatWindowNs of the first is the
// same request delivered twice and is ignored: timeout(1) and many
// supervisors signal the child and then its whole process group. A later
// signal kills at once (the default action), for a user who means it.
constexpr int64_t kRepeatWindowNs = 2'000'000'000;
std::atomic<int> g_stop_signal{0};
std::atomic<int64_t> g_first_signal_ns{0};

extern "C" void OnStopSignal(int sig) {
  timespec now = {};
  clock_gettime(CLOCK_MONOTONIC, &now);  // async-signal-safe
  const int64_t ns = int64_t{now.tv_sec} * 1'000'000'000 + now.tv_nsec;
  if (g_stop_signal.load() == 0) {
    g_first_signal_ns.store(ns);
    g_stop_signal.store(sig);
    // The request is taken: say so at once (write(2) is async-signal-safe;
    // the step in flight may take a while on a large model).
    static const char kTerm[] = "motionedit-train train: SIGTERM: stopping after the current step\n";
    static const char kInt[] = "motionedit-train train: SIGINT: stopping after the current step\n";
    const ssize_t ignored = sig == SIGINT ? write(STDERR_FILENO, kInt, sizeof(kInt) - 1)
                                          : write(STDERR_FILENO, kTerm, sizeof(kTerm) - 1);
    (void)ignored;
    return;
  }
  if (ns - g_first_signal_ns.load() < kRepeatWindowNs) return;
  signal(sig, SIG_DFL);
  raise(sig);
}

void InstallStopHandlers() {
  struct sigaction sa = {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace

const char kTrainUsage[] =
    "  train --config train.json --out DIR [--resume] [--steps N] [--batch_size B] [--device cpu|cuda]\n"
    "        [--lr X] [--checkpoint_every K] [--log_every K] [--dataset DIR] [--init_from CKPT] [--threads N]\n"
    "      train the edit model; --resume continues the run in DIR (docs/training.md);\n"
    "      SIGINT/SIGTERM checkpoint the current step and exit 130/143 (a second signal\n"
    "      more than 2 s later kills at once)\n";

int RunTrainCommand(const std::vector<std::string>& args) {
  if (!args.empty()) {
    std::fprintf(stderr, "motionedit-train train: error: unexpected argument '%s'\n", args[0].c_str());
    return 2;
  }
  const std::string config_path = absl::GetFlag(FLAGS_config), out = absl::GetFlag(FLAGS_out);
  if (config_path.empty() || out.empty()) {
    std::fprintf(stderr, "motionedit-train train: error: --config and --out are required\n");
    return 2;
  }
  auto config = train::LoadTrainConfig(config_path);
  if (!config.ok()) {
    std::fprintf(stderr, "motionedit-train train: error: %s\n", std::string(config.status().message()).c_str());
    return 1;
  }
  if (absl::GetFlag(FLAGS_steps) >= 0) config->steps = absl::GetFlag(FLAGS_steps);
  if (absl::GetFlag(FLAGS_batch_size) > 0) config->batch_size = absl::GetFlag(FLAGS_batch_size);
  if (!absl::GetFlag(FLAGS_device).empty()) config->device = absl::GetFlag(FLAGS_device);
  if (absl::GetFlag(FLAGS_lr) > 0) config->lr = absl::GetFlag(FLAGS_lr);
  if (absl::GetFlag(FLAGS_checkpoint_every) > 0) config->checkpoint_every = absl::GetFlag(FLAGS_checkpoint_every);
  if (absl::GetFlag(FLAGS_log_every) > 0) config->log_every = absl::GetFlag(FLAGS_log_every);
  if (!absl::GetFlag(FLAGS_dataset).empty()) config->dataset = absl::GetFlag(FLAGS_dataset);
  if (!absl::GetFlag(FLAGS_init_from).empty()) config->init_from = absl::GetFlag(FLAGS_init_from);
  if (absl::GetFlag(FLAGS_threads) > 0) config->threads = absl::GetFlag(FLAGS_threads);
  if (config->device != "cpu" && config->device != "cuda") {
    std::fprintf(stderr, "motionedit-train train: error: unknown device '%s' (cpu or cuda)\n", config->device.c_str());
    return 2;
  }
  if (config->dataset.empty()) {
    std::fprintf(stderr, "motionedit-train train: error: no dataset (config key 'dataset' or --dataset)\n");
    return 2;
  }

  ProgressBar bar("train", absl::GetFlag(FLAGS_progress));
  const int64_t total = config->steps;
  train::TrainerOptions opt;
  opt.out_dir = out;
  opt.resume = absl::GetFlag(FLAGS_resume);
  opt.on_step = [&](const train::StepLog& l) {
    std::string extra = absl::StrFormat("loss %.4f diff %.4f", l.loss, l.diffusion);
    if (l.similarity >= 0) extra += absl::StrFormat(" sim %.4f", l.similarity);
    if (l.aux >= 0) extra += absl::StrFormat(" aux %.4f", l.aux);
    if (l.trajectory >= 0) extra += absl::StrFormat(" traj %.4f", l.trajectory);
    if (l.heading >= 0) extra += absl::StrFormat(" heading %.4f", l.heading);
    if (l.text_joints >= 0) extra += absl::StrFormat(" tj %.4f", l.text_joints);
    if (l.text_family >= 0) extra += absl::StrFormat(" tf %.4f", l.text_family);
    if (l.text_side >= 0) extra += absl::StrFormat(" ts %.4f", l.text_side);
    if (l.length >= 0) extra += absl::StrFormat(" len %.4f", l.length);
    extra += absl::StrFormat(" %.1f samples/s", l.samples_per_s);
    bar.Update(l.step, total, extra);
  };
  opt.stop_requested = [] { return g_stop_signal.load() != 0; };
  auto trainer = train::Trainer::Create(*config, opt);
  if (!trainer.ok()) {
    std::fprintf(stderr, "motionedit-train train: error: %s\n", std::string(trainer.status().message()).c_str());
    return 1;
  }
  bar.StartAt((*trainer)->step());  // after loading, from the resumed step
  if ((*trainer)->step() > 0)
    std::fprintf(stderr, "motionedit-train train: resuming at step %lld\n",
                 static_cast<long long>((*trainer)->step()));
  InstallStopHandlers();
  absl::Status s = (*trainer)->Run();
  bar.Finish();
  if (absl::IsCancelled(s) && g_stop_signal.load() != 0) {
    const int sig = g_stop_signal.load();
    std::fprintf(stderr, "motionedit-train train: %s: %s\n", sig == SIGINT ? "SIGINT" : "SIGTERM",
                 std::string(s.message()).c_str());
    return 128 + sig;
  }
  if (!s.ok()) {
    std::fprintf(stderr, "motionedit-train train: error: %s\n", std::string(s.message()).c_str());
    return 1;
  }
  std::fprintf(stderr, "motionedit-train train: %lld steps; checkpoint %s/checkpoint\n",
               static_cast<long long>((*trainer)->step()), out.c_str());
  return 0;
}

}  // namespace motionedit::tools

// Tests of model/diffusion: the cosine schedule, forward noising and the
// prediction-type conversions, the three samplers against EXACT denoisers of
// known data distributions (a point mass and a Gaussian), respacing, the
// SDEdit start, determinism, errors, and two-scale guidance.
#include <cmath>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "model/diffusion/guidance.h"
#include "model/diffusion/sampler.h"
#include "model/diffusion/schedule.h"

namespace motionedit::diffusion {
namespace {

std::shared_ptr<const Schedule> MakeSchedule(int T = kDefaultNumTimesteps) {
  ScheduleOptions o;
  o.num_timesteps = T;
  absl::StatusOr<std::shared_ptr<const Schedule>> s = Schedule::Create(o);
  EXPECT_TRUE(s.ok()) << s.status();
  return *s;
}

double CosineAlphaBar(double t, double T) {
  const double kPi = 3.14159265358979323846;
  auto f = [&](double x) {
    const double c = std::cos(((x / T + 0.008) / 1.008) * kPi / 2.0);
    return c * c;
  };
  return f(t) / f(0.0);
}

// The exact posterior mean E[x0 | x_t] as a function of (x_t, ᾱ_t).
using X0Fn = std::function<torch::Tensor(const torch::Tensor& x_t, double alpha_bar)>;

// The denoiser output for `prediction` given the exact x0 estimate.
torch::Tensor ModelOutput(Prediction prediction, const torch::Tensor& x_t, const torch::Tensor& x0, double ab) {
  if (prediction == Prediction::kX0) return x0;
  return (x_t - std::sqrt(ab) * x0) / std::sqrt(1.0 - ab);
}

// Runs a whole reverse process from x_start with the exact denoiser `x0_fn`.
torch::Tensor RunSampler(const SamplerOptions& options, const std::shared_ptr<const Schedule>& schedule,
                  torch::Tensor x, const X0Fn& x0_fn, at::Generator& gen) {
  absl::StatusOr<std::unique_ptr<Sampler>> sampler = MakeSampler(options, schedule);
  EXPECT_TRUE(sampler.ok()) << sampler.status();
  if (!sampler.ok()) return x;
  Sampler& s = **sampler;
  for (int i = 0; i < s.num_steps(); ++i) {
    const double ab = schedule->alpha_bar(s.Timestep(i));
    const torch::Tensor out = ModelOutput(options.prediction, x, x0_fn(x, ab), ab);
    absl::StatusOr<torch::Tensor> next = s.Step(i, x, out, gen);
    EXPECT_TRUE(next.ok()) << next.status();
    if (!next.ok()) return x;
    x = *next;
  }
  EXPECT_TRUE(s.done());
  return x;
}

SamplerOptions Options(const std::string& name, int steps, Prediction prediction, double eta = 0.0) {
  SamplerOptions o;
  o.name = name;
  o.steps = steps;
  o.prediction = prediction;
  o.eta = eta;
  return o;
}

// ---------------------------------------------------------------- schedule

TEST(ScheduleTest, CosineValues) {
  const auto s = MakeSchedule();
  const int T = s->num_timesteps();
  ASSERT_EQ(T, 300);
  ASSERT_EQ(s->betas().size(), 301u);
  EXPECT_EQ(s->alpha_bar(0), 1.0);
  EXPECT_EQ(s->beta(0), 0.0);
  for (int t = 1; t <= T; ++t) {
    EXPECT_GT(s->beta(t), 0.0) << t;
    EXPECT_LE(s->beta(t), 0.999) << t;
    EXPECT_LT(s->alpha_bar(t), s->alpha_bar(t - 1)) << t;
    EXPECT_DOUBLE_EQ(s->alpha(t), 1.0 - s->beta(t));
    EXPECT_NEAR(s->alpha_bar(t), s->alpha_bar(t - 1) * s->alpha(t), 1e-15);
    if (t < T) {
      EXPECT_NEAR(s->alpha_bar(t) / CosineAlphaBar(t, T), 1.0, 1e-9) << t;
    }
  }
  EXPECT_EQ(s->beta(T), 0.999);  // capped: f(T) = 0
  EXPECT_LT(s->alpha_bar(T), 1e-6);
  EXPECT_GT(s->alpha_bar(T), 0.0);
  EXPECT_NEAR(s->beta(1), 1.0 - CosineAlphaBar(1, T), 1e-12);
  EXPECT_NEAR(s->alpha_bar(150), CosineAlphaBar(150, T), 1e-12);
}

TEST(ScheduleTest, ConfigurableAndErrors) {
  const auto s = MakeSchedule(1000);
  EXPECT_EQ(s->num_timesteps(), 1000);
  EXPECT_LT(s->alpha_bar(1000), 1e-6);
  ScheduleOptions bad;
  bad.num_timesteps = 0;
  EXPECT_FALSE(Schedule::Create(bad).ok());
  bad.num_timesteps = 300;
  bad.kind = "linear";
  absl::StatusOr<std::shared_ptr<const Schedule>> r = Schedule::Create(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("linear"), std::string::npos);
}

TEST(ScheduleTest, QSampleAndConversions) {
  const auto s = MakeSchedule();
  at::Generator gen = MakeGenerator(1);
  const torch::Tensor x0 = Noise({4, 5, 3}, gen);
  const torch::Tensor eps = Noise({4, 5, 3}, gen);
  const torch::Tensor t = torch::tensor({1, 57, 150, 300}, torch::kLong);
  const torch::Tensor xt = s->QSample(x0, t, eps);
  ASSERT_EQ(xt.sizes(), x0.sizes());
  EXPECT_EQ(xt.scalar_type(), torch::kFloat32);
  for (int b = 0; b < 4; ++b) {
    const int64_t tb = t[b].item<int64_t>();
    const double ab = s->alpha_bar(tb);
    const torch::Tensor expect = std::sqrt(ab) * x0[b] + std::sqrt(1.0 - ab) * eps[b];
    EXPECT_TRUE(torch::allclose(xt[b], expect, 1e-5, 1e-6)) << tb;
    EXPECT_TRUE(torch::allclose(s->QSample(x0[b], tb, eps[b]), expect, 1e-5, 1e-6));
  }
  // Per-sample conversions invert each other (t = 300 amplifies x0 errors by 1/√ᾱ_T).
  const torch::Tensor t3 = t.narrow(0, 0, 3);
  const torch::Tensor x3 = xt.narrow(0, 0, 3), x03 = x0.narrow(0, 0, 3), e3 = eps.narrow(0, 0, 3);
  EXPECT_TRUE(torch::allclose(X0FromEpsilon(*s, x3, t3, e3), x03, 1e-4, 1e-4));
  EXPECT_TRUE(torch::allclose(EpsilonFromX0(*s, xt, t, x0), eps, 1e-3, 1e-3));
  EXPECT_TRUE(torch::allclose(X0FromEpsilon(*s, xt[2], 150, eps[2]), x0[2], 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(EpsilonFromX0(*s, xt[1], 57, x0[1]), eps[1], 1e-4, 1e-4));
  // A one-element t applies to all samples.
  EXPECT_TRUE(torch::allclose(s->QSample(x0, torch::tensor({150}, torch::kLong), eps), s->QSample(x0, 150, eps)));
  EXPECT_TRUE(torch::equal(TrainingTarget(Prediction::kEpsilon, x0, eps), eps));
  EXPECT_TRUE(torch::equal(TrainingTarget(Prediction::kX0, x0, eps), x0));
  EXPECT_THROW(s->QSample(x0, torch::tensor({0, 1, 301, 2}, torch::kLong), eps), c10::Error);
}

TEST(ScheduleTest, SampleTimestepsUniformInOneToT) {
  const auto s = MakeSchedule();
  at::Generator gen = MakeGenerator(3);
  const torch::Tensor t = s->SampleTimesteps(20000, gen);
  EXPECT_EQ(t.scalar_type(), torch::kLong);
  EXPECT_EQ(t.min().item<int64_t>(), 1);
  EXPECT_EQ(t.max().item<int64_t>(), 300);
  EXPECT_NEAR(t.to(torch::kFloat64).mean().item<double>(), 150.5, 2.0);
}

TEST(PredictionTest, Parse) {
  EXPECT_EQ(*ParsePrediction("epsilon"), Prediction::kEpsilon);
  EXPECT_EQ(*ParsePrediction("eps"), Prediction::kEpsilon);
  EXPECT_EQ(*ParsePrediction("x0"), Prediction::kX0);
  EXPECT_EQ(*ParsePrediction("sample"), Prediction::kX0);
  EXPECT_STREQ(PredictionName(Prediction::kX0), "x0");
  absl::StatusOr<Prediction> bad = ParsePrediction("v_prediction");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("v_prediction"), std::string::npos);
}

// ------------------------------------------------------- timesteps, errors

TEST(SamplerTest, SpacedTimesteps) {
  std::vector<int64_t> all = *SpacedTimesteps(300, 300, 300);
  ASSERT_EQ(all.size(), 300u);
  for (int i = 0; i < 300; ++i) EXPECT_EQ(all[i], 300 - i);
  std::vector<int64_t> t50 = *SpacedTimesteps(300, 50, 300);
  ASSERT_EQ(t50.size(), 50u);
  EXPECT_EQ(t50.front(), 300);
  EXPECT_EQ(t50.back(), 6);
  for (size_t i = 1; i < t50.size(); ++i) EXPECT_EQ(t50[i - 1] - t50[i], 6);
  std::vector<int64_t> odd = *SpacedTimesteps(150, 7, 300);
  EXPECT_EQ(odd.front(), 150);
  for (size_t i = 1; i < odd.size(); ++i) EXPECT_GT(odd[i - 1], odd[i]);
  EXPECT_GE(odd.back(), 1);
  EXPECT_EQ(*SpacedTimesteps(10, 1, 300), std::vector<int64_t>{10});
  for (int steps = 1; steps <= 37; ++steps) {  // distinct for every steps ≤ start
    std::vector<int64_t> t = *SpacedTimesteps(37, steps, 300);
    for (size_t i = 1; i < t.size(); ++i) ASSERT_GT(t[i - 1], t[i]) << steps;
    ASSERT_GE(t.back(), 1);
  }
  EXPECT_FALSE(SpacedTimesteps(300, 0, 300).ok());
  EXPECT_FALSE(SpacedTimesteps(300, 301, 300).ok());
  EXPECT_FALSE(SpacedTimesteps(301, 10, 300).ok());
  EXPECT_FALSE(SpacedTimesteps(20, 21, 300).ok());
}

TEST(SamplerTest, OptionErrors) {
  const auto s = MakeSchedule();
  auto err = [&](const SamplerOptions& o) { return MakeSampler(o, s).status(); };
  SamplerOptions o;
  EXPECT_TRUE(MakeSampler(o, s).ok());  // defaults: ddpm, 300 steps, epsilon
  o.name = "euler";
  EXPECT_NE(err(o).message().find("euler"), std::string::npos);
  EXPECT_EQ(err(o).code(), absl::StatusCode::kInvalidArgument);
  o = SamplerOptions();
  o.steps = 0;
  EXPECT_FALSE(err(o).ok());
  o.steps = 301;
  EXPECT_FALSE(err(o).ok());
  o.steps = 300;
  o.start_timestep = 301;
  EXPECT_FALSE(err(o).ok());
  o.start_timestep = 100;  // 300 steps from τ0 = 100: too many
  EXPECT_FALSE(err(o).ok());
  o = Options("ddim", 10, Prediction::kEpsilon, -0.5);
  EXPECT_FALSE(err(o).ok());
  o.eta = 0.0;
  o.clip_x0 = -1.0;
  EXPECT_FALSE(err(o).ok());
  EXPECT_FALSE(MakeSampler(SamplerOptions(), nullptr).ok());
  for (const char* name : {"DDPM", "ddim", "dpm++2m", "dpmpp_2m"}) {
    absl::StatusOr<std::unique_ptr<Sampler>> ok = MakeSampler(Options(name, 10, Prediction::kX0), s);
    ASSERT_TRUE(ok.ok()) << name;
    EXPECT_EQ((*ok)->options().start_timestep, 300);
  }
}

// The registry is the one list: every name builds a sampler of that name,
// aliases and case map to it, defaults are the documented ones, and an
// unknown name's error lists the accepted names.
TEST(SamplerNamesTest, RegistryCanonicalNamesAliasesAndDefaults) {
  const auto s = MakeSchedule();
  EXPECT_EQ(SamplerNames(), (std::vector<std::string>{"ddpm", "ddim", "dpmpp2m"}));
  for (const SamplerInfo& info : Samplers()) {
    auto sampler = MakeSampler(Options(info.name, 10, Prediction::kX0), s);
    ASSERT_TRUE(sampler.ok()) << info.name;
    EXPECT_EQ((*sampler)->name(), info.name);
    EXPECT_GT(info.default_steps, 0);
    for (const std::string& alias : info.aliases) EXPECT_EQ(*CanonicalSamplerName(alias), info.name) << alias;
  }
  EXPECT_EQ(*CanonicalSamplerName("DPM-Solver++"), "dpmpp2m");
  EXPECT_EQ(*CanonicalSamplerName("DDIM"), "ddim");
  EXPECT_EQ(DefaultSteps("ddpm"), 300);
  EXPECT_EQ(DefaultSteps("ddim"), 50);
  EXPECT_EQ(DefaultSteps("dpm++2m"), 20);
  EXPECT_EQ(DefaultSteps("euler"), 0);
  EXPECT_EQ(SamplerNameList(), "ddpm, ddim or dpmpp2m");
  const absl::Status bad = CanonicalSamplerName("euler").status();
  EXPECT_EQ(bad.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("'euler' (expected ddpm, ddim or dpmpp2m)"), std::string::npos) << bad;
}

TEST(SamplerTest, StepProtocolErrors) {
  const auto s = MakeSchedule();
  std::unique_ptr<Sampler> sampler = *MakeSampler(Options("ddim", 2, Prediction::kEpsilon), s);
  at::Generator gen = MakeGenerator(0);
  const torch::Tensor x = torch::zeros({3, 4});
  EXPECT_FALSE(sampler->LastX0().defined());
  EXPECT_EQ(sampler->Step(1, x, x, gen).status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(sampler->Step(0, x, torch::zeros({3, 5}), gen).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(sampler->Step(0, x, x, gen).ok());
  EXPECT_TRUE(sampler->LastX0().defined());
  EXPECT_EQ(sampler->next_step(), 1);
  EXPECT_TRUE(sampler->Step(1, x, x, gen).ok());
  EXPECT_TRUE(sampler->done());
  EXPECT_FALSE(sampler->Step(2, x, x, gen).ok());
  EXPECT_EQ(sampler->NextTimestep(1), 0);
}

// ------------------------------------------------- exact denoiser: point mass

struct PointMassCase {
  std::string name;
  int steps;
  double eta;
  Prediction prediction;
};

void PrintTo(const PointMassCase& c, std::ostream* os) {
  *os << c.name << " steps=" << c.steps << " eta=" << c.eta << " " << PredictionName(c.prediction);
}

class PointMassTest : public ::testing::TestWithParam<PointMassCase> {};

// With an exact denoiser for a point mass at x*, every sampler must end at x*.
TEST_P(PointMassTest, EndsAtThePoint) {
  const PointMassCase& c = GetParam();
  const auto s = MakeSchedule();
  const torch::Tensor star = torch::tensor({1.5f, -2.0f, 0.25f, 3.0f, -0.75f}).repeat({8, 1});  // [8, 5]
  at::Generator gen = MakeGenerator(42);
  const torch::Tensor x_T = Noise(star.sizes(), gen);
  const torch::Tensor out =
      RunSampler(Options(c.name, c.steps, c.prediction, c.eta), s, x_T, [&](const torch::Tensor&, double) { return star; },
          gen);
  EXPECT_LT((out - star).abs().max().item<double>(), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(
    AllSamplers, PointMassTest,
    ::testing::Values(PointMassCase{"ddpm", 300, 0, Prediction::kEpsilon}, PointMassCase{"ddpm", 300, 0, Prediction::kX0},
                      PointMassCase{"ddpm", 50, 0, Prediction::kEpsilon}, PointMassCase{"ddpm", 50, 0, Prediction::kX0},
                      PointMassCase{"ddpm", 1, 0, Prediction::kEpsilon},
                      PointMassCase{"ddim", 50, 0, Prediction::kEpsilon}, PointMassCase{"ddim", 50, 0, Prediction::kX0},
                      PointMassCase{"ddim", 50, 1, Prediction::kEpsilon}, PointMassCase{"ddim", 17, 1, Prediction::kX0},
                      PointMassCase{"dpmpp2m", 10, 0, Prediction::kEpsilon},
                      PointMassCase{"dpmpp2m", 20, 0, Prediction::kX0},
                      PointMassCase{"dpmpp2m", 2, 0, Prediction::kEpsilon}),
    [](const ::testing::TestParamInfo<PointMassCase>& info) {
      return info.param.name + std::to_string(info.param.steps) + (info.param.eta > 0 ? "_eta1" : "") + "_" +
             PredictionName(info.param.prediction);
    });

// SDEdit-style start: noise the source to τ0 with QSample, run from τ0.
TEST(SamplerTest, StartTimestepEndsAtThePoint) {
  const auto s = MakeSchedule();
  const torch::Tensor star = torch::tensor({0.5f, -1.0f, 2.0f}).repeat({4, 1});
  const torch::Tensor source = torch::tensor({-1.0f, 1.0f, 0.0f}).repeat({4, 1});
  struct Case {
    const char* name;
    int start, steps;
  };
  for (const Case& c : {Case{"ddpm", 150, 150}, Case{"ddpm", 150, 30}, Case{"ddim", 90, 9}, Case{"dpmpp2m", 100, 10}}) {
    for (Prediction p : {Prediction::kEpsilon, Prediction::kX0}) {
      SamplerOptions o = Options(c.name, c.steps, p);
      o.start_timestep = c.start;
      std::unique_ptr<Sampler> sampler = *MakeSampler(o, s);
      EXPECT_EQ(sampler->Timestep(0), c.start);
      at::Generator gen = MakeGenerator(5);
      const torch::Tensor x = s->QSample(source, c.start, Noise(source.sizes(), gen));
      const torch::Tensor out = RunSampler(o, s, x, [&](const torch::Tensor&, double) { return star; }, gen);
      EXPECT_LT((out - star).abs().max().item<double>(), 1e-4) << c.name << " " << c.steps;
    }
  }
}

TEST(SamplerTest, ClipX0ClampsEstimates) {
  const auto s = MakeSchedule();
  const torch::Tensor star = torch::full({2, 3}, 3.0f);
  for (const char* name : {"ddpm", "ddim", "dpmpp2m"}) {
    SamplerOptions o = Options(name, 20, Prediction::kEpsilon);
    o.clip_x0 = 1.0;
    at::Generator gen = MakeGenerator(9);
    const torch::Tensor out = RunSampler(o, s, Noise({2, 3}, gen), [&](const torch::Tensor&, double) { return star; }, gen);
    EXPECT_LT((out - 1.0).abs().max().item<double>(), 1e-4) << name;
  }
}

TEST(SamplerTest, LastX0IsThePreview) {
  const auto s = MakeSchedule();
  const torch::Tensor star = torch::tensor({1.0f, 2.0f});
  std::unique_ptr<Sampler> sampler = *MakeSampler(Options("ddim", 5, Prediction::kEpsilon), s);
  at::Generator gen = MakeGenerator(2);
  torch::Tensor x = Noise({2}, gen);
  const double ab = s->alpha_bar(sampler->Timestep(0));
  x = *sampler->Step(0, x, ModelOutput(Prediction::kEpsilon, x, star, ab), gen);
  EXPECT_TRUE(torch::allclose(sampler->LastX0(), star, 1e-3, 1e-3));
  // x0-prediction: the sampler owns its copy of the estimate, so a caller
  // reusing its output buffer does not change the preview or the history.
  std::unique_ptr<Sampler> dpm = *MakeSampler(Options("dpmpp2m", 5, Prediction::kX0), s);
  torch::Tensor buffer = star.clone();
  x = *dpm->Step(0, x, buffer, gen);
  buffer.fill_(-100.0f);
  EXPECT_TRUE(torch::allclose(dpm->LastX0(), star));
}

// ------------------------------------------------- exact denoiser: Gaussian

// Data x0 ~ N(μ, diag σ²), per dimension. With x_t = a·x0 + s·ε (a² = ᾱ,
// s² = 1 − ᾱ): E[x0 | x_t] = μ + a·σ²/(a²σ² + s²)·(x_t − a·μ).
struct Gaussian {
  torch::Tensor mu = torch::tensor({1.5f, -0.5f, 0.0f});
  torch::Tensor sigma = torch::tensor({0.5f, 1.0f, 1.5f});

  torch::Tensor PosteriorMean(const torch::Tensor& x, double ab) const {
    const double a = std::sqrt(ab);
    const torch::Tensor var = sigma * sigma;
    return mu + (a * var / (ab * var + (1.0 - ab))) * (x - a * mu);
  }
  // The probability-flow ODE maps x_t to x_0 by matching standardised values
  // per dimension (each marginal is Gaussian and the 1-D flow is monotone).
  torch::Tensor FlowMap(const torch::Tensor& x_T, double ab) const {
    const double a = std::sqrt(ab);
    return mu + sigma * (x_T - a * mu) / (ab * sigma * sigma + (1.0 - ab)).sqrt();
  }
};

constexpr int64_t kGaussianSamples = 8000;

void ExpectMatchesGaussian(const torch::Tensor& samples, const Gaussian& g, const std::string& what) {
  const torch::Tensor mean = samples.mean(0), std = samples.std(0);
  for (int d = 0; d < 3; ++d) {
    const double mu = g.mu[d].item<double>(), sigma = g.sigma[d].item<double>();
    const double n = static_cast<double>(samples.size(0));
    EXPECT_NEAR(mean[d].item<double>(), mu, 4.0 * sigma / std::sqrt(n) + 0.01) << what << " dim " << d;
    EXPECT_NEAR(std[d].item<double>() / sigma, 1.0, 0.05) << what << " dim " << d;
  }
}

// The output moments (mean, std) of dimension d of the respaced DDPM chain
// (= DDIM η = 1) driven by the exact posterior mean, propagated in closed
// form: each step is affine in x_t plus Gaussian noise. Even with an exact
// denoiser the chain under-disperses when steps are coarse (the reverse
// variance β̃ ignores Var[x0 | x_t]): ≈ 6 % low at 50 steps for σ = 0.5,
// ≈ 1 % at 300.
std::pair<double, double> DdpmChainMoments(const Schedule& s, const std::vector<int64_t>& timesteps, double mu,
                                           double sigma) {
  double mean = 0.0, var = 1.0;  // x_T ~ N(0, 1)
  for (size_t i = 0; i < timesteps.size(); ++i) {
    const int64_t t = timesteps[i], p = i + 1 < timesteps.size() ? timesteps[i + 1] : 0;
    const double ab_t = s.alpha_bar(t), ab_p = s.alpha_bar(p), a = std::sqrt(ab_t);
    const double k = a * sigma * sigma / (ab_t * sigma * sigma + 1.0 - ab_t);  // x̂0 = μ(1 − k·a) + k·x_t
    const double beta = 1.0 - ab_t / ab_p;
    const double c1 = std::sqrt(ab_p) * beta / (1.0 - ab_t);
    const double c2 = std::sqrt(1.0 - beta) * (1.0 - ab_p) / (1.0 - ab_t);
    const double gain = c1 * k + c2;
    mean = gain * mean + c1 * mu * (1.0 - k * a);
    var = gain * gain * var + (1.0 - ab_p) / (1.0 - ab_t) * beta;
  }
  return {mean, std::sqrt(var)};
}

struct GaussianCase {
  std::string name;
  int steps;
  double eta;
};

void PrintTo(const GaussianCase& c, std::ostream* os) {
  *os << c.name << " steps=" << c.steps << " eta=" << c.eta;
}

class GaussianTest : public ::testing::TestWithParam<GaussianCase> {};

// Every sampler reproduces the data distribution's mean and std; ε- and
// x0-prediction denoisers (the same exact posterior) give the same samples.
// Stochastic chains also match their closed-form output moments tightly.
TEST_P(GaussianTest, ReproducesMeanAndStd) {
  const GaussianCase& c = GetParam();
  const auto s = MakeSchedule();
  const Gaussian g;
  const bool stochastic = c.name == "ddpm" || c.eta > 0.0;
  torch::Tensor result[2];
  for (Prediction p : {Prediction::kEpsilon, Prediction::kX0}) {
    const std::string what = c.name + " " + PredictionName(p);
    at::Generator gen = MakeGenerator(1234);
    const torch::Tensor x_T = Noise({kGaussianSamples, 3}, gen);
    const torch::Tensor out = RunSampler(Options(c.name, c.steps, p, c.eta), s, x_T,
                                         [&](const torch::Tensor& x, double ab) { return g.PosteriorMean(x, ab); }, gen);
    result[p == Prediction::kX0] = out;
    if (!stochastic || c.steps >= 150) ExpectMatchesGaussian(out, g, what);
    if (stochastic) {
      const std::vector<int64_t> ts = *SpacedTimesteps(300, c.steps, 300);
      const torch::Tensor mean = out.mean(0), std = out.std(0);
      for (int d = 0; d < 3; ++d) {
        const auto [m, sd] = DdpmChainMoments(*s, ts, g.mu[d].item<double>(), g.sigma[d].item<double>());
        EXPECT_NEAR(mean[d].item<double>(), m, 4.0 * sd / std::sqrt(double(kGaussianSamples))) << what << " " << d;
        EXPECT_NEAR(std[d].item<double>() / sd, 1.0, 0.03) << what << " dim " << d;
      }
    }
  }
  EXPECT_LT((result[0] - result[1]).abs().max().item<double>(), 2e-3);
}

INSTANTIATE_TEST_SUITE_P(AllSamplers, GaussianTest,
                         ::testing::Values(GaussianCase{"ddpm", 300, 0}, GaussianCase{"ddpm", 50, 0},
                                           GaussianCase{"ddim", 150, 1}, GaussianCase{"ddim", 25, 1},
                                           GaussianCase{"ddim", 100, 0}, GaussianCase{"dpmpp2m", 20, 0},
                                           GaussianCase{"dpmpp2m", 10, 0}),
                         [](const ::testing::TestParamInfo<GaussianCase>& info) {
                           return info.param.name + std::to_string(info.param.steps) +
                                  (info.param.eta > 0 ? "_eta1" : "");
                         });

// The deterministic samplers solve the probability-flow ODE: per sample they
// must approach its exact solution, DPM-Solver++(2M) (second order) much
// faster than DDIM (first order).
TEST(GaussianFlowTest, DeterministicSamplersFollowTheOde) {
  const auto s = MakeSchedule();
  const Gaussian g;
  at::Generator gen = MakeGenerator(77);
  const torch::Tensor x_T = Noise({2000, 3}, gen);
  const torch::Tensor exact = g.FlowMap(x_T, s->alpha_bar(300));
  auto error = [&](const std::string& name, int steps, Prediction p) {
    const torch::Tensor out = RunSampler(Options(name, steps, p), s, x_T,
                                  [&](const torch::Tensor& x, double ab) { return g.PosteriorMean(x, ab); }, gen);
    return (out - exact).abs().max().item<double>();
  };
  for (Prediction p : {Prediction::kEpsilon, Prediction::kX0}) {
    const char* what = PredictionName(p);
    const double ddim20 = error("ddim", 20, p), ddim40 = error("ddim", 40, p), ddim300 = error("ddim", 300, p);
    const double dpm20 = error("dpmpp2m", 20, p), dpm40 = error("dpmpp2m", 40, p), dpm300 = error("dpmpp2m", 300, p);
    // First order: halving the step size halves the error.
    EXPECT_NEAR(ddim20 / ddim40, 2.0, 0.3) << what;
    EXPECT_LT(ddim300, 0.03) << what;
    // Second order: halving the step size divides the error by ~3-4.
    EXPECT_GT(dpm20 / dpm40, 2.5) << what;
    EXPECT_LT(dpm20, 0.1) << what;
    EXPECT_LT(dpm40, 0.03) << what;
    EXPECT_LT(dpm20, 0.3 * ddim20) << what;
    EXPECT_LT(dpm300, 2e-3) << what;
  }
}

// DDIM with η = 1 is DDPM: same chain, same noise draws from the same seed.
TEST(GaussianFlowTest, DdimEta1IsDdpm) {
  const auto s = MakeSchedule();
  const Gaussian g;
  torch::Tensor out[2];
  for (int k = 0; k < 2; ++k) {
    at::Generator gen = MakeGenerator(11);
    const torch::Tensor x_T = Noise({500, 3}, gen);
    out[k] = RunSampler(Options(k == 0 ? "ddpm" : "ddim", 50, Prediction::kEpsilon, 1.0), s, x_T,
                 [&](const torch::Tensor& x, double ab) { return g.PosteriorMean(x, ab); }, gen);
  }
  EXPECT_LT((out[0] - out[1]).abs().max().item<double>(), 1e-4);
}

// SDEdit with an exact denoiser: sources drawn from the data distribution,
// noised to τ0 and denoised, are again distributed as the data.
TEST(GaussianFlowTest, StartTimestepKeepsTheDistribution) {
  const auto s = MakeSchedule();
  const Gaussian g;
  at::Generator gen = MakeGenerator(21);
  const torch::Tensor source = g.mu + g.sigma * Noise({kGaussianSamples, 3}, gen);
  for (const char* name : {"ddpm", "dpmpp2m"}) {
    SamplerOptions o = Options(name, 25, Prediction::kEpsilon);
    o.start_timestep = 120;
    const torch::Tensor x = s->QSample(source, 120, Noise(source.sizes(), gen));
    ExpectMatchesGaussian(
        RunSampler(o, s, x, [&](const torch::Tensor& xt, double ab) { return g.PosteriorMean(xt, ab); }, gen), g, name);
  }
}

// --------------------------------------------------------------- determinism

TEST(SamplerTest, SameSeedSameResultDifferentSeedDiffers) {
  const auto s = MakeSchedule();
  const Gaussian g;
  auto run = [&](const char* name, uint64_t seed) {
    at::Generator gen = MakeGenerator(seed);
    return RunSampler(Options(name, 30, Prediction::kEpsilon, 1.0), s, Noise({16, 3}, gen),
               [&](const torch::Tensor& x, double ab) { return g.PosteriorMean(x, ab); }, gen);
  };
  for (const char* name : {"ddpm", "ddim", "dpmpp2m"}) {
    EXPECT_TRUE(torch::equal(run(name, 7), run(name, 7))) << name;
    EXPECT_FALSE(torch::allclose(run(name, 7), run(name, 8))) << name;
  }
}

TEST(NoiseTest, ShapeDtypeAndSeed) {
  at::Generator a = MakeGenerator(5), b = MakeGenerator(5);
  const torch::Tensor x = Noise({3, 207}, a), y = Noise({3, 207}, b);
  EXPECT_EQ(x.sizes(), (std::vector<int64_t>{3, 207}));
  EXPECT_EQ(x.scalar_type(), torch::kFloat32);
  EXPECT_TRUE(x.device().is_cpu());
  EXPECT_TRUE(torch::equal(x, y));
  EXPECT_EQ(Noise({2}, a, torch::kFloat64).scalar_type(), torch::kFloat64);
}

// ------------------------------------------------------------------ guidance

TEST(GuidanceTest, Formula) {
  const torch::Tensor u = torch::full({2, 3}, 1.0f), m = torch::full({2, 3}, 3.0f), tm = torch::full({2, 3}, 4.0f);
  EXPECT_TRUE(torch::allclose(CombineGuidance(u, m, tm), torch::full({2, 3}, 7.0f)));  // 1 + 2·2 + 2·1
  EXPECT_TRUE(torch::allclose(CombineGuidance(u, m, tm, 0.0, 0.0), u));
  EXPECT_TRUE(torch::allclose(CombineGuidance(u, m, tm, 0.0, 1.0), m));
  EXPECT_TRUE(torch::allclose(CombineGuidance(u, m, tm, 1.0, 1.0), tm));
  EXPECT_TRUE(torch::allclose(CombineGuidance(u, m, tm, 3.0, 0.5), torch::full({2, 3}, 1.0f + 1.0f + 3.0f)));
}

TEST(GuidanceTest, BatchedLayout) {
  const int64_t B = 2;
  const torch::Tensor u = torch::arange(B * 4, torch::kFloat32).reshape({B, 4});
  const torch::Tensor m = u + 10.0, tm = u + 30.0;
  const torch::Tensor batched = *StackBranches(u, m, tm);
  ASSERT_EQ(batched.size(0), 3 * B);
  EXPECT_TRUE(torch::equal(batched.narrow(0, 0, B), u));      // rows [0, B)
  EXPECT_TRUE(torch::equal(batched.narrow(0, B, B), m));      // rows [B, 2B)
  EXPECT_TRUE(torch::equal(batched.narrow(0, 2 * B, B), tm));  // rows [2B, 3B)
  const GuidanceBranches br = *SplitBranches(batched);
  EXPECT_TRUE(torch::equal(br.m, m));
  const GuidanceScales def;
  EXPECT_TRUE(torch::allclose(*CombineBatchedGuidance(batched, {def}), CombineGuidance(u, m, tm)));
  const std::vector<GuidanceScales> per_slot = {{1.0, 0.0}, {2.5, 1.5}};
  const torch::Tensor guided = *CombineBatchedGuidance(batched, per_slot);
  EXPECT_TRUE(torch::allclose(guided[0], CombineGuidance(u[0], m[0], tm[0], 1.0, 0.0)));
  EXPECT_TRUE(torch::allclose(guided[1], CombineGuidance(u[1], m[1], tm[1], 2.5, 1.5)));
  const torch::Tensor t = torch::tensor({300, 17}, torch::kLong);
  EXPECT_TRUE(torch::equal(RepeatForBranches(t), torch::tensor({300, 17, 300, 17, 300, 17}, torch::kLong)));
  EXPECT_FALSE(SplitBranches(torch::zeros({4, 2})).ok());
  EXPECT_FALSE(StackBranches(u, m, torch::zeros({3, 4})).ok());
  EXPECT_FALSE(CombineBatchedGuidance(batched, std::vector<GuidanceScales>(3)).ok());
}

// A fake three-branch x0 denoiser whose branches are point masses: with one
// batched forward per step over two slots at different step counts, each
// slot's guided sample lands on the guided point u + s_m(m−u) + s_t(tm−m).
TEST(GuidanceTest, GuidedSamplingWithFakeDenoiser) {
  const auto s = MakeSchedule();
  const torch::Tensor pu = torch::tensor({0.0f, 1.0f}), pm = torch::tensor({1.0f, 1.0f}),
                      ptm = torch::tensor({1.0f, 3.0f});
  const std::vector<GuidanceScales> scales = {{2.0, 2.0}, {1.0, 0.5}};
  std::vector<std::unique_ptr<Sampler>> slots;
  slots.push_back(*MakeSampler(Options("ddim", 10, Prediction::kX0), s));
  slots.push_back(*MakeSampler(Options("dpmpp2m", 6, Prediction::kX0), s));
  std::vector<at::Generator> gens = {MakeGenerator(1), MakeGenerator(2)};
  std::vector<torch::Tensor> x = {Noise({2}, gens[0]), Noise({2}, gens[1])};
  while (!slots[0]->done() || !slots[1]->done()) {
    // The batched forward: rows [0,B) = u, [B,2B) = m, [2B,3B) = tm; every
    // slot contributes (even a finished one, whose output is ignored).
    const torch::Tensor batched = *StackBranches(torch::stack({pu, pu}), torch::stack({pm, pm}), torch::stack({ptm, ptm}));
    const torch::Tensor guided = *CombineBatchedGuidance(batched, scales);
    for (int b = 0; b < 2; ++b) {
      if (slots[b]->done()) continue;
      x[b] = *slots[b]->Step(slots[b]->next_step(), x[b], guided[b], gens[b]);
    }
  }
  for (int b = 0; b < 2; ++b) {
    const torch::Tensor expect = CombineGuidance(pu, pm, ptm, scales[b].text, scales[b].source);
    EXPECT_TRUE(torch::allclose(x[b], expect, 1e-5, 1e-5)) << b;
  }
}

}  // namespace
}  // namespace motionedit::diffusion

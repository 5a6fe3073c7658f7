// Helpers shared by the network tests. Header-only; no state.
#ifndef MOTIONEDIT_TESTS_NN_TEST_UTIL_H_
#define MOTIONEDIT_TESTS_NN_TEST_UTIL_H_

#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "gtest/gtest.h"
#include "model/nn/checkpoint.h"
#include "model/nn/edit_model.h"
#include "model/nn/model_config.h"
#include "tests/nn_test_fake_text.h"

namespace motionedit::testing {

// adaLN-Zero, the zero output layer and the zero-started projections make a
// fresh model's parts silent: draws N(0, 0.05) into every parameter whose
// name `perturb` accepts, so that a test sees the whole network.
inline void PerturbParameters(nn::EditModel& m, const std::function<bool(const std::string&)>& perturb) {
  torch::NoGradGuard g;
  for (auto& p : m->named_parameters())
    if (perturb(p.key())) p.value().normal_(0, 0.05);
}

// A model without a new part and one with it, over one fake text encoder,
// both in eval mode, drawn after torch::manual_seed(seed): the pair the
// "a new part changes nothing" tests compare.
struct ModelPair {
  nn::EditModel without{nullptr}, with{nullptr};
};
inline ModelPair MakeModelPair(const nn::ModelConfig& without, const nn::ModelConfig& with, uint64_t seed) {
  torch::manual_seed(seed);
  auto text = std::make_shared<FakeTextEncoder>();
  ModelPair p{*nn::MakeEditModel(without, text), *nn::MakeEditModel(with, text)};
  p.without->eval();
  p.with->eval();
  return p;
}

// An adaLN modulation or the output layer: the parameters that start at zero
// in every model.
inline bool IsAdaOrOutput(const std::string& name) {
  return name.find("ada") != std::string::npos || name.rfind("out.", 0) == 0;
}

// Copies every tensor of `from` into `to`, which holds them all plus new
// ones whose names start with `prefix`: those must be zero (a new part that
// starts silent). Returns how many new tensors `to` has.
inline int CopyIntoWithNewAtZero(nn::EditModel& from, nn::EditModel& to, const std::string& prefix) {
  const auto have = nn::CheckpointTensors(from);
  auto into = nn::CheckpointTensors(to);
  torch::NoGradGuard g;
  int added = 0;
  for (auto& [name, t] : into) {
    if (name.rfind(prefix, 0) == 0) {
      ++added;
      EXPECT_EQ(t.abs().max().item<float>(), 0.0f) << name << " starts at zero";
      continue;
    }
    EXPECT_EQ(have.count(name), 1u) << name;
    if (have.count(name)) t.copy_(have.at(name));
  }
  EXPECT_EQ(into.size(), have.size() + added);
  return added;
}

inline float MaxDiff(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().max().item<float>(); }

}  // namespace motionedit::testing

#endif  // MOTIONEDIT_TESTS_NN_TEST_UTIL_H_

// The one transformer layer stack (model/layers/transformer.h): our
// checkpoints' names and order, CLIP's names and order, and the same numbers
// from both namings.
#include <string>
#include <vector>

#include <torch/torch.h>

#include "gtest/gtest.h"
#include "model/layers/transformer.h"

namespace motionedit {
namespace {

using layers::EncoderStack;
using layers::LayerOptions;

std::vector<std::string> Names(torch::nn::Module& m) {
  std::vector<std::string> out;
  for (const auto& p : m.named_parameters()) out.push_back(p.key());
  return out;
}

LayerOptions Options(const layers::LayerNames& names) {
  LayerOptions o;
  o.dim = 16;
  o.heads = 4;
  o.ff = 32;
  o.names = names;
  return o;
}

TEST(LayersTest, OurNamesKeepTheCheckpointsOrder) {
  EncoderStack stack(2, Options(layers::kMotionEditNames), /*final_norm=*/true);
  const std::vector<std::string> n = Names(*stack);
  ASSERT_EQ(n.size(), 2u * 16 + 2);
  // ln1, ln2, attn (q, k, v, out), ff (fc1, fc2): the order the bundled
  // checkpoint and a saved optimizer state were written in.
  const std::vector<std::string> first = {"layers.0.ln1.weight",    "layers.0.ln1.bias",     "layers.0.ln2.weight",
                                          "layers.0.ln2.bias",      "layers.0.attn.q.weight", "layers.0.attn.q.bias",
                                          "layers.0.attn.k.weight", "layers.0.attn.k.bias",   "layers.0.attn.v.weight",
                                          "layers.0.attn.v.bias",   "layers.0.attn.out.weight", "layers.0.attn.out.bias"};
  for (size_t i = 0; i < first.size(); ++i) EXPECT_EQ(n[i], first[i]) << i;
  EXPECT_EQ(n[12], "layers.0.ff.fc1.weight");
  EXPECT_EQ(n.back(), "norm.bias");
}

TEST(LayersTest, ClipNamesAreHuggingFacesInItsOrder) {
  EncoderStack stack(1, Options(layers::kClipNames), /*final_norm=*/false);
  const std::vector<std::string> n = Names(*stack);
  ASSERT_EQ(n.size(), 16u);
  EXPECT_EQ(n[0], "layers.0.self_attn.q_proj.weight");
  EXPECT_EQ(n[7], "layers.0.self_attn.out_proj.bias");
  EXPECT_EQ(n[8], "layers.0.layer_norm1.weight");
  EXPECT_EQ(n[10], "layers.0.mlp.fc1.weight");
  EXPECT_EQ(n.back(), "layers.0.layer_norm2.bias");
}

// Copying the weights across the two namings (by role) gives the same output:
// one implementation, two sets of names.
TEST(LayersTest, BothNamingsComputeTheSameLayer) {
  torch::manual_seed(3);
  EncoderStack ours(2, Options(layers::kMotionEditNames), /*final_norm=*/false);
  EncoderStack clip(2, Options(layers::kClipNames), /*final_norm=*/false);
  const std::vector<std::pair<std::string, std::string>> roles = {
      {"attn.q", "self_attn.q_proj"}, {"attn.k", "self_attn.k_proj"}, {"attn.v", "self_attn.v_proj"},
      {"attn.out", "self_attn.out_proj"}, {"ln1", "layer_norm1"}, {"ln2", "layer_norm2"},
      {"ff.fc1", "mlp.fc1"},          {"ff.fc2", "mlp.fc2"}};
  auto src = ours->named_parameters();
  auto dst = clip->named_parameters();
  torch::NoGradGuard no_grad;
  int copied = 0;
  for (int layer = 0; layer < 2; ++layer)
    for (const auto& [a, b] : roles)
      for (const char* leaf : {".weight", ".bias"}) {
        const std::string prefix = "layers." + std::to_string(layer) + ".";
        dst[prefix + b + leaf].copy_(src[prefix + a + leaf]);
        ++copied;
      }
  EXPECT_EQ(copied, static_cast<int>(dst.size()));
  ours->eval();
  clip->eval();
  const torch::Tensor x = torch::randn({3, 5, 16});
  const torch::Tensor mask = torch::tensor({1, 1, 1, 0, 0}, torch::kBool).expand({3, 5});
  const torch::Tensor a = ours(x, mask), b = clip(x, mask);
  EXPECT_TRUE(torch::allclose(a, b, 1e-6, 1e-7));
  // The padding keys never change a real row.
  torch::Tensor y = x.clone();
  y.slice(1, 3, 5).normal_();
  EXPECT_TRUE(torch::allclose(ours(y, mask).slice(1, 0, 3), a.slice(1, 0, 3), 1e-5, 1e-6));
}

}  // namespace
}  // namespace motionedit

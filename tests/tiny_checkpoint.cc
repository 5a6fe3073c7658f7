#include "tests/tiny_checkpoint.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "model/data/stats.h"
#include "model/nn/checkpoint.h"
#include "model/text/learned_text_encoder.h"
#include "model/text/word_vectors.h"

namespace motionedit::testing {

std::string WriteTinyCheckpoint(const std::string& dir, int max_frames, unsigned seed, double lambda_text_joints,
                                double lambda_text_family, double lambda_text_side) {
  std::vector<std::string> words = {"raise", "your", "left", "right", "arm", "higher", "walk", "faster", "slower",
                                    "do", "it", "turn", "squat", "deeper", "kick", "steps"};
  std::vector<float> vecs(words.size() * 8);
  for (size_t i = 0; i < vecs.size(); ++i) vecs[i] = static_cast<float>(std::sin(i * 0.37));
  auto table = text::WordVectorTable::FromVectors(words, vecs, 8, "tiny table");
  EXPECT_TRUE(table.ok());
  nn::ModelConfig c = *nn::PresetConfig("tiny");
  c.max_frames = max_frames;
  c.lambda_text_joints = lambda_text_joints;
  c.lambda_text_family = lambda_text_family;
  c.lambda_text_side = lambda_text_side;
  auto enc = text::MakeLearnedTextEncoder(c.text, *table);
  EXPECT_TRUE(enc.ok()) << enc.status();
  torch::manual_seed(seed);
  auto model = nn::MakeEditModel(c, *enc);
  EXPECT_TRUE(model.ok()) << model.status();
  data::FeatureStats stats;
  for (int d = 0; d < motion::kFeatureDims; ++d) stats.mean[d] = 0, stats.std[d] = 1, stats.raw_std[d] = 1;
  data::TargetStats ts;
  for (auto& s : ts.std) s = 1;
  EXPECT_TRUE(nn::SaveCheckpoint(dir, *model, stats, &ts).ok());
  return dir;
}

}  // namespace motionedit::testing

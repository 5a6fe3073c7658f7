// A tiny stand-in text encoder for network tests: hashed words -> a learned
// embedding, mean-pooled (the states: each word's embedding). Not thread-safe (like the real encoders).
#ifndef MOTIONEDIT_TESTS_NN_TEST_FAKE_TEXT_H_
#define MOTIONEDIT_TESTS_NN_TEST_FAKE_TEXT_H_

#include <algorithm>
#include <functional>
#include <sstream>

#include "model/text/text_encoder.h"

namespace motionedit::testing {

class FakeTextEncoder : public text::TextEncoderImpl {
 public:
  explicit FakeTextEncoder(int dim = 16) : dim_(dim) {
    table_ = register_module("table", torch::nn::Embedding(64, dim));
  }
  absl::StatusOr<torch::Tensor> Encode(const std::vector<std::string>& texts, const torch::Device& device) override {
    absl::StatusOr<text::TextStates> s = EncodeStates(texts, device);
    if (!s.ok()) return s.status();
    return s->pooled;
  }
  // words: each word's embedding, zero-padded to the longest instruction.
  absl::StatusOr<text::TextStates> EncodeStates(const std::vector<std::string>& texts,
                                                const torch::Device& device) override {
    if (texts.empty()) return absl::InvalidArgumentError("empty batch");
    std::vector<torch::Tensor> rows, words;
    int64_t longest = 0;
    for (const auto& t : texts) {
      std::istringstream in(t);
      std::vector<int64_t> ids;
      for (std::string w; in >> w;) ids.push_back(static_cast<int64_t>(std::hash<std::string>()(w) % 64));
      if (ids.empty()) return absl::InvalidArgumentError("empty instruction");
      words.push_back(table_(torch::tensor(ids).to(device)));
      rows.push_back(words.back().mean(0));
      longest = std::max<int64_t>(longest, static_cast<int64_t>(ids.size()));
    }
    text::TextStates out;
    out.pooled = torch::stack(rows);
    out.mask = torch::zeros({static_cast<int64_t>(texts.size()), longest}, torch::kBool);
    for (size_t i = 0; i < words.size(); ++i) {
      out.mask[static_cast<int64_t>(i)].narrow(0, 0, words[i].size(0)).fill_(true);
      words[i] = torch::constant_pad_nd(words[i], {0, 0, 0, longest - words[i].size(0)}, 0);
    }
    out.words = torch::stack(words);
    out.mask = out.mask.to(device);
    return out;
  }
  int output_dim() const override { return dim_; }
  std::string kind() const override { return "fake"; }
  std::string content_hash() const override { return "fake"; }

 private:
  int dim_;
  torch::nn::Embedding table_{nullptr};
};

}  // namespace motionedit::testing

#endif  // MOTIONEDIT_TESTS_NN_TEST_FAKE_TEXT_H_

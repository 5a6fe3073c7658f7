// A tiny stand-in text encoder for network tests: hashed words -> a learned
// embedding, mean-pooled. Not thread-safe (like the real encoders).
#ifndef MOTIONEDIT_TESTS_NN_TEST_FAKE_TEXT_H_
#define MOTIONEDIT_TESTS_NN_TEST_FAKE_TEXT_H_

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
    if (texts.empty()) return absl::InvalidArgumentError("empty batch");
    std::vector<torch::Tensor> rows;
    for (const auto& t : texts) {
      std::istringstream in(t);
      std::vector<int64_t> ids;
      for (std::string w; in >> w;) ids.push_back(static_cast<int64_t>(std::hash<std::string>()(w) % 64));
      if (ids.empty()) return absl::InvalidArgumentError("empty instruction");
      rows.push_back(table_(torch::tensor(ids).to(device)).mean(0));
    }
    return torch::stack(rows);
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

// The `clip` text encoder on tiny random CLIP-shaped weights (width 64, two
// layers, heads from config.json) written through WriteSafeTensors with the
// Hugging Face tensor names; the real CLIP weights cannot be downloaded here.
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "model/io/safetensors.h"
#include "model/text/clip_tokenizer.h"
#include "model/text/text_encoder.h"
#include "model/text/text_transformer.h"
#include "tests/test_util.h"
#include "tests/text_test_fixtures.h"

namespace motionedit::text {
namespace {

using ::testing::HasSubstr;

constexpr int64_t kVocabRows = 42, kContext = 16, kWidth = 64, kLayers = 2, kInter = 128;

struct TinyClip {
  int64_t vocab_rows = kVocabRows;
  int heads = 2;             // written to config.json; 0: no config.json
  std::string config_extra;  // more text_config fields, e.g. "\"hidden_size\": 32"
  std::string drop;          // tensor left out
  std::string wrong_shape;   // tensor written with one row/column less
};

io::TensorData Random(std::vector<int64_t> shape, double scale, double offset = 0.0) {
  torch::Tensor t = torch::randn(shape) * scale + offset;
  std::vector<float> v(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
  return io::TensorData::FromFloats(std::move(shape), v);
}

io::TensorMap TinyTensors(const TinyClip& o) {
  torch::manual_seed(7);
  io::TensorMap m;
  const std::string p = "text_model.";
  m[p + "embeddings.token_embedding.weight"] = Random({o.vocab_rows, kWidth}, 0.5);
  m[p + "embeddings.position_embedding.weight"] = Random({kContext, kWidth}, 0.5);
  for (int i = 0; i < kLayers; ++i) {
    const std::string l = p + "encoder.layers." + std::to_string(i) + ".";
    for (const char* proj : {"q_proj", "k_proj", "v_proj", "out_proj"}) {
      m[l + "self_attn." + proj + ".weight"] = Random({kWidth, kWidth}, 0.15);
      m[l + "self_attn." + proj + ".bias"] = Random({kWidth}, 0.05);
    }
    for (const char* ln : {"layer_norm1", "layer_norm2"}) {
      m[l + ln + ".weight"] = Random({kWidth}, 0.1, 1.0);
      m[l + ln + ".bias"] = Random({kWidth}, 0.1);
    }
    m[l + "mlp.fc1.weight"] = Random({kInter, kWidth}, 0.15);
    m[l + "mlp.fc1.bias"] = Random({kInter}, 0.05);
    m[l + "mlp.fc2.weight"] = Random({kWidth, kInter}, 0.1);
    m[l + "mlp.fc2.bias"] = Random({kWidth}, 0.05);
  }
  m[p + "final_layer_norm.weight"] = Random({kWidth}, 0.1, 1.0);
  m[p + "final_layer_norm.bias"] = Random({kWidth}, 0.1);
  // Present in real files and ignored.
  std::vector<int64_t> pos_ids(kContext);
  for (int64_t i = 0; i < kContext; ++i) pos_ids[i] = i;
  m[p + "embeddings.position_ids"] = io::TensorData::FromInt64s({1, kContext}, pos_ids);
  m["text_projection.weight"] = Random({32, kWidth}, 0.1);
  m["vision_model.embeddings.class_embedding"] = Random({48}, 0.1);
  m["logit_scale"] = Random({}, 0.1);
  if (!o.drop.empty()) m.erase(o.drop);
  if (!o.wrong_shape.empty()) {
    std::vector<int64_t> shape = m.at(o.wrong_shape).shape;
    shape.back() -= 1;
    m[o.wrong_shape] = Random(shape, 0.1);
  }
  return m;
}

TinyClip With(int heads, std::string drop = "", std::string wrong_shape = "",
              std::string config_extra = "", int64_t vocab_rows = kVocabRows) {
  TinyClip o;
  o.heads = heads;
  o.drop = std::move(drop);
  o.wrong_shape = std::move(wrong_shape);
  o.config_extra = std::move(config_extra);
  o.vocab_rows = vocab_rows;
  return o;
}

std::string WriteTinyClip(const std::string& name, const TinyClip& o = {}) {
  const std::string dir = testing::MakeTempDir(name);
  EXPECT_TRUE(io::WriteSafeTensors(dir + "/model.safetensors", TinyTensors(o)).ok());
  std::ofstream(dir + "/vocab.json") << kVocab;
  std::ofstream(dir + "/merges.txt") << kMerges;
  if (o.heads > 0) {
    std::ofstream(dir + "/config.json")
        << "{\"model_type\": \"clip\", \"text_config\": {\"num_attention_heads\": " << o.heads
        << ", \"hidden_act\": \"quick_gelu\", \"layer_norm_eps\": 1e-05"
        << (o.config_extra.empty() ? "" : ", ") << o.config_extra << "}}";
  }
  return dir;
}

std::shared_ptr<TextEncoderImpl> MakeClip(const std::string& dir, const std::string& hash = "") {
  TextEncoderConfig config;
  config.kind = "clip";
  config.path = dir;
  config.hash = hash;
  absl::StatusOr<std::shared_ptr<TextEncoderImpl>> enc = MakeTextEncoder(config);
  EXPECT_TRUE(enc.ok()) << enc.status();
  return enc.ok() ? *enc : nullptr;
}

torch::Tensor Get(const io::TensorMap& m, const std::string& name) {
  const io::TensorData& t = m.at("text_model." + name);
  std::vector<float> v = *t.ToFloats();
  return torch::from_blob(v.data(), t.shape, torch::kFloat).clone();
}

// An independent, deliberately plain forward pass of CLIP's text model (one
// sequence, per-head loops, hand-written layer norm): pooled state at the last id.
torch::Tensor ReferencePooled(const io::TensorMap& m, const std::vector<int64_t>& ids,
                              int64_t heads) {
  const int64_t n = static_cast<int64_t>(ids.size()), dh = kWidth / heads;
  const auto layer_norm = [](const torch::Tensor& x, const torch::Tensor& w,
                             const torch::Tensor& b) {
    const torch::Tensor mu = x.mean(-1, true);
    const torch::Tensor var = (x - mu).pow(2).mean(-1, true);
    return (x - mu) / torch::sqrt(var + 1e-5) * w + b;
  };
  const torch::Tensor tok = Get(m, "embeddings.token_embedding.weight");
  const torch::Tensor pos = Get(m, "embeddings.position_embedding.weight");
  torch::Tensor x = torch::zeros({n, kWidth});
  for (int64_t t = 0; t < n; ++t) x[t] = tok[ids[t]] + pos[t];
  for (int i = 0; i < kLayers; ++i) {
    const std::string l = "encoder.layers." + std::to_string(i) + ".";
    const auto linear = [&](const torch::Tensor& in, const std::string& name) {
      return in.matmul(Get(m, l + name + ".weight").t()) + Get(m, l + name + ".bias");
    };
    torch::Tensor h =
        layer_norm(x, Get(m, l + "layer_norm1.weight"), Get(m, l + "layer_norm1.bias"));
    const torch::Tensor q = linear(h, "self_attn.q_proj"), k = linear(h, "self_attn.k_proj"),
                        v = linear(h, "self_attn.v_proj");
    torch::Tensor ctx = torch::zeros({n, kWidth});
    for (int64_t head = 0; head < heads; ++head) {
      const torch::Tensor qh = q.slice(1, head * dh, (head + 1) * dh);
      const torch::Tensor kh = k.slice(1, head * dh, (head + 1) * dh);
      const torch::Tensor vh = v.slice(1, head * dh, (head + 1) * dh);
      torch::Tensor s = qh.matmul(kh.t()) / std::sqrt(static_cast<double>(dh));
      for (int64_t a = 0; a < n; ++a)
        for (int64_t b = a + 1; b < n; ++b) s[a][b] = -INFINITY;
      ctx.slice(1, head * dh, (head + 1) * dh) = torch::softmax(s, 1).matmul(vh);
    }
    x = x + linear(ctx, "self_attn.out_proj");
    h = layer_norm(x, Get(m, l + "layer_norm2.weight"), Get(m, l + "layer_norm2.bias"));
    torch::Tensor f = linear(h, "mlp.fc1");
    f = f * torch::sigmoid(1.702 * f);
    x = x + linear(f, "mlp.fc2");
  }
  x = layer_norm(x, Get(m, "final_layer_norm.weight"), Get(m, "final_layer_norm.bias"));
  return x[n - 1];
}

torch::Tensor Ids(const std::vector<int64_t>& ids) {
  return torch::tensor(ids, torch::kLong).unsqueeze(0);
}

TEST(ClipTextEncoderTest, LoadsAndEncodes) {
  const auto enc = MakeClip(WriteTinyClip("clip-load"));
  ASSERT_TRUE(enc);
  EXPECT_EQ(enc->kind(), "clip");
  EXPECT_EQ(enc->output_dim(), kWidth);
  EXPECT_EQ(enc->content_hash().rfind("fnv1a64:", 0), 0u);
  EXPECT_TRUE(enc->parameters().empty());  // frozen weights are not checkpointed
  absl::StatusOr<torch::Tensor> out =
      enc->Encode({"Hello, World!!", "don't 42 abc", "hello"}, torch::kCPU);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->sizes(), (std::vector<int64_t>{3, kWidth}));
  EXPECT_FALSE(out->requires_grad());
  EXPECT_TRUE(torch::isfinite(*out).all().item<bool>());
}

TEST(ClipTextEncoderTest, MatchesAPlainReferenceForward) {
  const TinyClip o;
  const std::string dir = WriteTinyClip("clip-reference", o);
  const auto enc = MakeClip(dir);
  ASSERT_TRUE(enc);
  absl::StatusOr<torch::Tensor> out = enc->Encode({"Hello, World!!", "don't 42 abc"}, torch::kCPU);
  ASSERT_TRUE(out.ok()) << out.status();
  const io::TensorMap m = TinyTensors(o);
  const torch::Tensor ref0 = ReferencePooled(m, {38, 9, 1, 17, 19, 39}, 2);
  const torch::Tensor ref1 = ReferencePooled(m, {38, 23, 26, 27, 28, 29, 32, 39}, 2);
  EXPECT_TRUE(torch::allclose((*out)[0], ref0, 1e-4, 1e-5)) << (*out)[0] - ref0;
  EXPECT_TRUE(torch::allclose((*out)[1], ref1, 1e-4, 1e-5));
}

TEST(ClipTextEncoderTest, PooledOutputIsTheEotState) {
  const std::string dir = WriteTinyClip("clip-eot");
  absl::StatusOr<std::shared_ptr<ClipTextModelImpl>> model = LoadClipTextModel(dir);
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ((*model)->config().heads, 2);
  EXPECT_EQ((*model)->config().layers, kLayers);
  EXPECT_EQ((*model)->config().context_length, kContext);
  EXPECT_EQ((*model)->config().intermediate, kInter);
  torch::NoGradGuard no_grad;
  // "Hello, World!!" padded to the full context with zeros, or with other ids.
  std::vector<int64_t> ids = {38, 9, 1, 17, 19, 39};
  std::vector<int64_t> zeros = ids, noise = ids;
  zeros.resize(kContext, 0);
  for (int64_t i = noise.size(); i < kContext; ++i) noise.push_back((i * 7) % 38);
  const torch::Tensor eot = torch::tensor({int64_t{5}});
  const torch::Tensor a = (*model)->Pooled(Ids(zeros), eot);
  const torch::Tensor b = (*model)->Pooled(Ids(noise), eot);
  const torch::Tensor c = (*model)->Pooled(Ids(ids), eot);
  EXPECT_TRUE(torch::allclose(a, b, 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(a, c, 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(a[0], (*model)->Hidden(Ids(zeros))[0][5]));
  std::vector<int64_t> other = zeros;
  other[3] = 23;  // "world" -> "don"
  const torch::Tensor d = (*model)->Pooled(Ids(other), eot);
  EXPECT_GT((a - d).abs().max().item<float>(), 1e-3);

  // Through Encode: batch companions and their lengths do not change a row.
  const auto enc = MakeClip(dir);
  ASSERT_TRUE(enc);
  const torch::Tensor alone = *enc->Encode({"hello, world!!"}, torch::kCPU);
  const torch::Tensor batch =
      *enc->Encode({"hello world hello world don't 42", "Hello, World!!"}, torch::kCPU);
  EXPECT_TRUE(torch::allclose(alone[0], batch[1], 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(alone[0], a[0], 1e-5, 1e-6));

  // EncodeStates: the states up to each row's EOT, the pooled row among them.
  absl::StatusOr<TextStates> s = enc->EncodeStates({"hello world hello world don't 42", "Hello, World!!"}, torch::kCPU);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_TRUE(torch::allclose(s->pooled, batch, 1e-6, 1e-7));
  EXPECT_EQ(s->mask[1].sum().item<int64_t>(), 6);  // start, 4 tokens, end
  EXPECT_TRUE(torch::allclose(s->words[1][5], a[0], 1e-5, 1e-6));
  EXPECT_EQ(s->words[1].narrow(0, 6, s->words.size(1) - 6).abs().max().item<float>(), 0.0f);
}

TEST(ClipTextEncoderTest, CausalMaskHidesLaterTokens) {
  absl::StatusOr<std::shared_ptr<ClipTextModelImpl>> model =
      LoadClipTextModel(WriteTinyClip("clip-causal"));
  ASSERT_TRUE(model.ok()) << model.status();
  torch::NoGradGuard no_grad;
  const std::vector<int64_t> ids = {38, 9, 1, 17, 19, 39, 0, 0};
  std::vector<int64_t> changed = ids;
  changed[4] = 9;
  const torch::Tensor h1 = (*model)->Hidden(Ids(ids))[0];
  const torch::Tensor h2 = (*model)->Hidden(Ids(changed))[0];
  EXPECT_TRUE(torch::allclose(h1.slice(0, 0, 4), h2.slice(0, 0, 4), 1e-5, 1e-6));
  for (int t = 4; t < 8; ++t) EXPECT_GT((h1[t] - h2[t]).abs().max().item<float>(), 1e-3) << t;
}

TEST(ClipTextEncoderTest, WeightsAreFrozenAndHashed) {
  const std::string dir = WriteTinyClip("clip-frozen");
  absl::StatusOr<std::shared_ptr<ClipTextModelImpl>> model = LoadClipTextModel(dir);
  ASSERT_TRUE(model.ok()) << model.status();
  for (const auto& p : (*model)->named_parameters())
    EXPECT_FALSE(p.value().requires_grad()) << p.key();
  const std::string hash = (*model)->content_hash();
  EXPECT_EQ(MakeClip(dir, hash)->content_hash(), hash);

  TextEncoderConfig config;
  config.kind = "clip";
  config.path = dir;
  config.hash = "fnv1a64:0000000000000000";
  absl::StatusOr<std::shared_ptr<TextEncoderImpl>> wrong = MakeTextEncoder(config);
  EXPECT_TRUE(absl::IsFailedPrecondition(wrong.status())) << wrong.status();
}

TEST(ClipTextEncoderTest, HeadsComeFromConfigJsonOrWidth) {
  absl::StatusOr<std::shared_ptr<ClipTextModelImpl>> one =
      LoadClipTextModel(WriteTinyClip("clip-noconfig", With(0)));
  ASSERT_TRUE(one.ok()) << one.status();
  EXPECT_EQ((*one)->config().heads, 1);  // width / 64
  absl::StatusOr<std::shared_ptr<ClipTextModelImpl>> two =
      LoadClipTextModel(WriteTinyClip("clip-config"));
  ASSERT_TRUE(two.ok());
  torch::NoGradGuard no_grad;
  const torch::Tensor ids = Ids({38, 9, 1, 17, 39});
  EXPECT_FALSE(torch::allclose((*one)->Hidden(ids), (*two)->Hidden(ids)));

  absl::StatusOr<std::shared_ptr<ClipTextModelImpl>> three =
      LoadClipTextModel(WriteTinyClip("clip-3heads", With(3)));
  EXPECT_THAT(std::string(three.status().message()), HasSubstr("heads"));
  absl::StatusOr<std::shared_ptr<ClipTextModelImpl>> mismatch =
      LoadClipTextModel(WriteTinyClip("clip-mismatch", With(2, "", "", "\"hidden_size\": 512")));
  EXPECT_THAT(std::string(mismatch.status().message()), HasSubstr("config.json"));
  EXPECT_THAT(std::string(mismatch.status().message()), HasSubstr("hidden_size"));
}

TEST(ClipTextEncoderTest, MissingTensorIsNamed) {
  const std::string name = "text_model.encoder.layers.1.mlp.fc2.bias";
  TextEncoderConfig config;
  config.kind = "clip";
  config.path = WriteTinyClip("clip-missing", With(2, name));
  absl::StatusOr<std::shared_ptr<TextEncoderImpl>> enc = MakeTextEncoder(config);
  EXPECT_TRUE(absl::IsNotFound(enc.status())) << enc.status();
  EXPECT_THAT(std::string(enc.status().message()), HasSubstr("'" + name + "'"));
  EXPECT_THAT(std::string(enc.status().message()), HasSubstr("model.safetensors"));

  config.path =
      WriteTinyClip("clip-missing-emb", With(2, "text_model.embeddings.token_embedding.weight"));
  EXPECT_THAT(std::string(MakeTextEncoder(config).status().message()),
              HasSubstr("text_model.embeddings.token_embedding.weight"));

  config.path = testing::MakeTempDir("clip-empty-dir");
  EXPECT_TRUE(absl::IsNotFound(MakeTextEncoder(config).status()));
}

TEST(ClipTextEncoderTest, WrongShapeIsNamed) {
  const std::string name = "text_model.encoder.layers.0.layer_norm2.weight";
  absl::StatusOr<std::shared_ptr<ClipTextModelImpl>> model =
      LoadClipTextModel(WriteTinyClip("clip-shape", With(2, "", name)));
  EXPECT_TRUE(absl::IsInvalidArgument(model.status())) << model.status();
  EXPECT_THAT(std::string(model.status().message()), HasSubstr("'" + name + "'"));
  EXPECT_THAT(std::string(model.status().message()), HasSubstr("[63]"));
  EXPECT_THAT(std::string(model.status().message()), HasSubstr("[64]"));

  const std::string q = "text_model.encoder.layers.1.self_attn.k_proj.weight";
  model = LoadClipTextModel(WriteTinyClip("clip-shape-k", With(2, "", q)));
  EXPECT_THAT(std::string(model.status().message()), HasSubstr("'" + q + "'"));
}

TEST(ClipTextEncoderTest, VocabularyMustFitTheEmbedding) {
  TextEncoderConfig config;
  config.kind = "clip";
  config.path = WriteTinyClip("clip-small-emb", With(2, "", "", "", 40));
  absl::StatusOr<std::shared_ptr<TextEncoderImpl>> enc = MakeTextEncoder(config);
  EXPECT_FALSE(enc.ok());
  EXPECT_THAT(std::string(enc.status().message()), HasSubstr("vocab.json"));
}

TEST(ClipTextEncoderTest, RejectsEmptyInput) {
  const auto enc = MakeClip(WriteTinyClip("clip-empty"));
  ASSERT_TRUE(enc);
  EXPECT_TRUE(absl::IsInvalidArgument(enc->Encode({}, torch::kCPU).status()));
  absl::StatusOr<torch::Tensor> blank = enc->Encode({"hello", "  \t "}, torch::kCPU);
  EXPECT_TRUE(absl::IsInvalidArgument(blank.status()));
  EXPECT_THAT(std::string(blank.status().message()), HasSubstr("no tokens"));
}

}  // namespace
}  // namespace motionedit::text

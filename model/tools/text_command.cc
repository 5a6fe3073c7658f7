#include "model/tools/text_command.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <unordered_set>

#include "absl/flags/declare.h"
#include "absl/flags/flag.h"
#include "absl/strings/str_format.h"
#include "model/data/edits.h"
#include "model/engine/length_policy.h"
#include "model/motion/skeleton.h"
#include "model/nn/checkpoint.h"
#include "model/text/word_vectors.h"

ABSL_DECLARE_FLAG(std::string, out);
ABSL_DECLARE_FLAG(std::string, model);  // eval_command.cc

ABSL_FLAG(std::string, table, "", "text vocab: the full word table (default: the fetched one)");
ABSL_FLAG(int, words, 20000, "text vocab: how many of the most frequent words to keep");
ABSL_FLAG(std::string, wordings, "",
          "text check: a JSON file of instructions by family, e.g. assets/data/wording_check_s29.json");

namespace motionedit::tools {

const char kTextUsage[] =
    "  text vocab --out FILE [--table PATH] [--words N]\n"
    "      the N most frequent words of the word table plus every word of the edit phrasings\n"
    "  text similarity --model DIR TEXT TEXT [TEXT...]\n"
    "      cosine similarity of the model's pooled text vectors of the instructions (a diagnostic)\n"
    "  text check --model DIR --wordings FILE.json\n"
    "      how many instructions of each family ({\"family\": [instruction, ...]}) the text-family head names right\n";

namespace {

int Fail(const std::string& message) {
  std::fprintf(stderr, "motionedit-train text: error: %s\n", message.c_str());
  return 1;
}

// How alike a model's text encoder makes instructions: the cosine similarity
// of their pooled vectors (what EncodeCondition projects), row by row.
int Similarity(const std::vector<std::string>& texts) {
  const std::string model = absl::GetFlag(FLAGS_model);
  if (model.empty() || texts.size() < 2) {
    std::fprintf(stderr, "motionedit-train text: error: text similarity needs --model DIR and two or more instructions\n");
    return 2;
  }
  auto ck = nn::LoadCheckpoint(model);
  if (!ck.ok()) return Fail(std::string(ck.status().message()));
  torch::NoGradGuard no_grad;
  auto v = ck->model->EncodeText(texts);
  if (!v.ok()) return Fail(std::string(v.status().message()));
  const torch::Tensor u = torch::nn::functional::normalize(
      v->to(torch::kFloat64), torch::nn::functional::NormalizeFuncOptions().dim(1));
  const torch::Tensor sim = torch::matmul(u, u.t()).contiguous();
  const auto a = sim.accessor<double, 2>();
  for (size_t i = 0; i < texts.size(); ++i) {
    std::printf("%2zu %-40s", i + 1, texts[i].substr(0, 40).c_str());
    for (size_t j = 0; j < texts.size(); ++j) std::printf(" %6.3f", a[i][j]);
    std::printf("\n");
  }
  // With the text-joints head: the joints it reads in each instruction.
  const torch::Tensor logits = ck->model->TextJointLogits(*v);
  if (logits.defined()) {
    const torch::Tensor p = torch::sigmoid(logits).to(torch::kFloat64).contiguous();
    const auto pa = p.accessor<double, 2>();
    std::printf("text-joints head, joints above 0.5:\n");
    for (size_t i = 0; i < texts.size(); ++i) {
      std::string named;
      for (int j = 0; j < motion::kNumJoints; ++j)
        if (pa[i][j] > 0.5) named += absl::StrFormat(" %s %.2f", motion::kJointNames[j], pa[i][j]);
      std::printf("%2zu%s\n", i + 1, named.empty() ? " none" : named.c_str());
    }
  }
  // With the text-family head: the edit family it names for each instruction.
  const torch::Tensor family_logits = ck->model->TextFamilyLogits(*v);
  if (family_logits.defined()) {
    const auto [top_p, top_k] = torch::softmax(family_logits.to(torch::kFloat64), 1).topk(2, 1);
    const torch::Tensor p = top_p.contiguous(), k = top_k.contiguous();
    const auto tp = p.accessor<double, 2>();
    const auto tw = k.accessor<int64_t, 2>();
    const std::vector<data::EditFamily>& families = data::AllEditFamilies();
    std::printf("text-family head, the two likeliest families:\n");
    for (size_t i = 0; i < texts.size(); ++i) {
      std::printf("%2zu %s %.2f, %s %.2f\n", i + 1, families[tw[i][0]].name.c_str(), tp[i][0],
                  families[tw[i][1]].name.c_str(), tp[i][1]);
    }
  }
  // With the text-side head: the chance it gives each side.
  const torch::Tensor side_logits = ck->model->TextSideLogits(*v);
  if (side_logits.defined()) {
    const torch::Tensor p = torch::softmax(side_logits.to(torch::kFloat64), 1).contiguous();
    const auto pa = p.accessor<double, 2>();
    std::printf("text-side head, the side an edit changes alone:\n");
    for (size_t i = 0; i < texts.size(); ++i) std::printf("%2zu left %.2f, right %.2f\n", i + 1, pa[i][0], pa[i][1]);
  }
  // With the length head: the target / source frame ratio it asks for, and
  // whether the engine's length policy acts on it (engine/length_policy.h).
  const torch::Tensor length = ck->model->TextLengthLogRatio(*v);
  if (length.defined()) {
    const torch::Tensor r = length.to(torch::kFloat64).contiguous();
    const auto ra = r.accessor<double, 1>();
    std::printf("length head, target / source frames (the engine acts beyond x%.2f either way):\n",
                engine::kLengthPolicyMinRatio);
    for (size_t i = 0; i < texts.size(); ++i)
      std::printf("%2zu x%.2f%s\n", i + 1, std::exp(ra[i]),
                  engine::PolicyTargetFrames(ra[i], 1000, 100000) == 1000 ? " (keeps the length)" : "");
  }
  return 0;
}

// How well a model's text encoder reads the edit out of wordings it was not
// trained on: the share of each family's instructions whose likeliest family
// by the text-family head is that family, and the misreadings.
int Check() {
  const std::string model = absl::GetFlag(FLAGS_model), path = absl::GetFlag(FLAGS_wordings);
  if (model.empty() || path.empty()) {
    std::fprintf(stderr, "motionedit-train text: error: text check needs --model DIR and --wordings FILE\n");
    return 2;
  }
  absl::StatusOr<data::ExtraPhrasings> wordings = data::ReadFamilyTexts(path, "instruction");
  if (!wordings.ok()) return Fail(std::string(wordings.status().message()));
  std::vector<std::string> texts;
  std::vector<int> want;
  for (const auto& [name, list] : *wordings) {
    const int family = *data::EditFamilyIndex(name);  // ReadFamilyTexts checked the name
    texts.insert(texts.end(), list.begin(), list.end());
    want.insert(want.end(), list.size(), family);
  }
  if (texts.empty()) return Fail(absl::StrFormat("%s holds no instructions", path));
  auto ck = nn::LoadCheckpoint(model);
  if (!ck.ok()) return Fail(std::string(ck.status().message()));
  torch::NoGradGuard no_grad;
  auto v = ck->model->EncodeText(texts);
  if (!v.ok()) return Fail(std::string(v.status().message()));
  const torch::Tensor logits = ck->model->TextFamilyLogits(*v);
  if (!logits.defined())
    return Fail(absl::StrFormat("%s has no text-family head (model config lambda_text_family)", model));
  const torch::Tensor read = logits.argmax(1).to(torch::kInt64).contiguous();
  const auto r = read.accessor<int64_t, 1>();
  const std::vector<data::EditFamily>& families = data::AllEditFamilies();
  std::vector<int> right(families.size(), 0), total(families.size(), 0);
  int all_right = 0;
  std::string misread;
  for (size_t i = 0; i < texts.size(); ++i) {
    ++total[want[i]];
    if (r[i] == want[i]) {
      ++right[want[i]];
      ++all_right;
    } else {
      absl::StrAppendFormat(&misread, "  %-16s read as %-16s %s\n", families[want[i]].name, families[r[i]].name,
                            texts[i]);
    }
  }
  std::printf("text-family head on %s: %d of %zu read right (%.1f %%)\n", path.c_str(), all_right, texts.size(),
              100.0 * all_right / texts.size());
  for (size_t k = 0; k < families.size(); ++k)
    if (total[k] > 0) std::printf("  %-16s %2d / %2d\n", families[k].name.c_str(), right[k], total[k]);
  if (!misread.empty()) std::printf("misread:\n%s", misread.c_str());
  return 0;
}

}  // namespace

int RunTextCommand(const std::vector<std::string>& args) {
  if (!args.empty() && args[0] == "similarity") return Similarity({args.begin() + 1, args.end()});
  if (args.size() == 1 && args[0] == "check") return Check();
  if (args.size() != 1 || args[0] != "vocab") {
    std::fprintf(stderr, "motionedit-train text: error: expected `text vocab`, `text similarity` or `text check`\n%s",
                 kTextUsage);
    return 2;
  }
  const std::string out = absl::GetFlag(FLAGS_out);
  const int keep = absl::GetFlag(FLAGS_words);
  if (out.empty()) {
    std::fprintf(stderr, "motionedit-train text: error: --out is required\n");
    return 2;
  }
  if (keep < 1) {
    std::fprintf(stderr, "motionedit-train text: error: --words must be >= 1\n");
    return 2;
  }
  const std::string path = absl::GetFlag(FLAGS_table).empty() ? text::DefaultWordVectorsPath() : absl::GetFlag(FLAGS_table);
  auto table = text::WordVectorTable::Load(path);
  if (!table.ok()) return Fail(std::string(table.status().message()));
  const text::WordVectorTable& t = **table;
  std::vector<int> rows;
  std::unordered_set<int> chosen;
  for (int r = 0; r < std::min(keep, t.size()); ++r) rows.push_back(r), chosen.insert(r);
  int added = 0, missing = 0;
  for (const data::EditFamily& f : data::AllEditFamilies()) {
    std::vector<std::string> all = f.phrasings;
    all.insert(all.end(), f.held_out_phrasings.begin(), f.held_out_phrasings.end());
    for (const std::string& p : all) {
      auto tokens = t.Tokenize(p, 1000);
      if (!tokens.ok()) continue;
      for (const text::WordToken& w : *tokens) {
        if (w.row == text::kUnknownWord) {
          ++missing;
        } else if (chosen.insert(w.row).second) {
          rows.push_back(w.row);
          ++added;
        }
      }
    }
  }
  std::vector<std::string> words;
  std::vector<float> vectors(rows.size() * static_cast<size_t>(t.dim()));
  for (size_t i = 0; i < rows.size(); ++i) {
    words.push_back(t.word(rows[i]));
    t.CopyRow(rows[i], vectors.data() + i * t.dim());
  }
  if (absl::Status s = text::WriteWordVectorTable(out, words, vectors, t.dim(), "F16"); !s.ok())
    return Fail(std::string(s.message()));
  std::printf("wrote %zu words (%d most frequent + %d from the edit phrasings; %d phrasing words not in the table) "
              "to %s\n", words.size(), std::min(keep, t.size()), added, missing, out.c_str());
  return 0;
}

}  // namespace motionedit::tools

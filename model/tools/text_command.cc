#include "model/tools/text_command.h"

#include <cstdio>
#include <string>
#include <unordered_set>

#include "absl/flags/declare.h"
#include "absl/flags/flag.h"
#include "model/data/edits.h"
#include "model/text/word_vectors.h"

ABSL_DECLARE_FLAG(std::string, out);

ABSL_FLAG(std::string, table, "", "text vocab: the full word table (default: the fetched one)");
ABSL_FLAG(int, words, 20000, "text vocab: how many of the most frequent words to keep");

namespace motionedit::tools {

const char kTextUsage[] =
    "  text vocab --out FILE [--table PATH] [--words N]\n"
    "      the N most frequent words of the word table plus every word of the edit phrasings\n";

namespace {

int Fail(const std::string& message) {
  std::fprintf(stderr, "motionedit-train text: error: %s\n", message.c_str());
  return 1;
}

}  // namespace

int RunTextCommand(const std::vector<std::string>& args) {
  if (args.size() != 1 || args[0] != "vocab") {
    std::fprintf(stderr, "motionedit-train text: error: expected `text vocab`\n%s", kTextUsage);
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

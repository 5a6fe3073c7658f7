// Edit families of the synthetic dataset: what an instruction such as "raise
// your left arm higher" does to an action's parameters, which actions it
// applies to, and the phrasings it is said with (some held out of training to
// measure generalisation to new wording). Immutable tables; thread-safe.
#ifndef MOTIONEDIT_MODEL_DATA_EDITS_H_
#define MOTIONEDIT_MODEL_DATA_EDITS_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "model/data/actions.h"
#include "model/data/rng.h"

namespace motionedit::data {

struct EditFamily {
  std::string name;
  // Timing edits (faster, earlier, ...) change when things happen rather than
  // which poses occur: every moving joint and every frame counts as changed.
  bool timing = false;
  std::vector<Action> actions;
  // Templates; "{side}" = left/right, "{limb}" = arm/hand/leg/foot as fits.
  std::vector<std::string> phrasings;
  std::vector<std::string> held_out_phrasings;
};

const std::vector<EditFamily>& AllEditFamilies();

// Training phrasings added to the table's: family name -> templates (with
// "{side}" and "{limb}" as in the table, and "{noun}" / "{ing}" for the
// action, ActionWords), e.g. a file written blind to the
// table and the probes (assets/data/phrasings_blind_s19.json). A training
// instruction is drawn from the family's phrasings and these together;
// held-out phrasings are unchanged. Without extras every draw is as before.
using ExtraPhrasings = std::map<std::string, std::vector<std::string>>;
// Reads {"family": ["text", ...], ...} (what: the texts' name in errors,
// e.g. "phrasing"): an unknown family, a value that is not a list, a
// non-string or empty text, or an unreadable file is an error naming it.
absl::StatusOr<ExtraPhrasings> ReadFamilyTexts(const std::string& path, const std::string& what);
// Reads {"family": ["template", ...], ...} by ReadFamilyTexts: an unknown family, a non-string
// or empty template, or an unreadable file is an error naming it. Templates
// that NearlyMatchHeldOut are dropped (held-out wording stays unseen), each
// noted in *dropped when given.
absl::StatusOr<ExtraPhrasings> ReadExtraPhrasings(const std::string& path,
                                                  std::vector<std::string>* dropped = nullptr);

// Whether a training template would leak a held-out phrasing of any family:
// it contains one, or it has three or more content words (fillers such as
// "the", "your", "please" aside) and shares 60 % or more of the union of
// content words with one. *which names that held-out phrasing.
bool NearlyMatchesHeldOut(const std::string& phrasing, std::string* which = nullptr);
absl::StatusOr<int> EditFamilyIndex(const std::string& name);

// A concrete edit: source and target parameters and the instruction.
struct EditInstance {
  ActionParams source;
  ActionParams target;
  std::string instruction;
  int family = 0;
  int phrasing = 0;          // index into phrasings, or into held_out_phrasings
  bool held_out_phrasing = false;
};

// How an instruction names the action it edits: templates (only added ones;
// the table's have none) may hold "{noun}" ("slow the {noun} down" -> "slow
// the walk down") and "{ing}" ("keep your arms still while {ing}").
struct ActionWords {
  std::string noun = "motion";
  std::string ing = "moving";
};
// The words for an action or a source clip's name: the generator's action
// names ("walk", "side_step") and `data sources` file names
// ("00334-squat+punch-mirrored.npz": the first action, the lower body's).
// Anything else (a user's own take) is named "motion" / "moving".
ActionWords WordsForAction(const std::string& name);

// An instruction for `family` naming `side` and `limb` ("arm" or "leg"; drawn
// as arm/hand or leg/foot) and the source's action (`action`: its name, see
// WordsForAction), from the held-out phrasings with `use_held_out`; sets
// *phrasing to the template's index (extras count on after the table's).
// For edits made by the operators (ops/edit_operator.h) on any source.
std::string PhraseEdit(int family, bool use_held_out, Side side, const std::string& limb, Rng& rng,
                       const ExtraPhrasings* extra, int* phrasing, const std::string& action = "");

// Every instruction the training phrasings of `family` can give (each
// template filled with both sides and every limb word), undecorated.
std::vector<std::string> TrainingWordings(int family);

// Draws an edit of `family` on a random action it applies to. With
// `use_held_out`, the instruction comes from the held-out phrasings.
EditInstance MakeEdit(int family, bool use_held_out, Rng& rng, const ExtraPhrasings* extra = nullptr);

}  // namespace motionedit::data

#endif  // MOTIONEDIT_MODEL_DATA_EDITS_H_

#include "model/data/edits.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "absl/strings/ascii.h"
#include "nlohmann/json.hpp"

namespace motionedit::data {
namespace {

using A = Action;

const std::vector<EditFamily>& Table() {
  static const std::vector<EditFamily>* const kTable = new std::vector<EditFamily>{
      {"raise_arm", false, {A::kWave, A::kRaiseArms, A::kPunch, A::kArmCircles, A::kStand, A::kWalk, A::kJog},
       {"raise your {side} arm higher", "lift the {side} arm higher", "{side} arm higher",
        "bring your {side} arm up more", "hold the {side} arm up higher", "put your {side} hand up higher",
        "move the {side} arm higher up", "reach higher with your {side} arm", "your {side} arm should go higher", "lift your {side} hand more", "the {side} arm needs to be higher", "raise the {side} hand a lot higher", "{side} arm up higher please",
        "could you raise the {side} arm some more", "the {side} arm should end up higher",
        "{side} arm is too low", "not so low with the {side} arm",
        "lift up your {side} arm slightly more", "the {side} hand should be held higher",
        "get the {side} arm way up", "try to reach up higher with your {side} hand",
        "higher with the {side} arm please", "stretch your {side} arm further up",
        "the {side} arm needs more height", "keep your {side} arm raised higher",
        "don't let the {side} arm drop so low",
        "can you get your {side} arm up higher", "the {side} arm is hanging too low",
        "stop keeping the {side} arm so low", "{side} hand up", "your {side} arm isn't high enough",
        "lift the {side} arm up toward shoulder height", "up with the {side} arm",
        "bring the {side} hand up above where it is now", "keep the {side} arm lifted up as you go",
        "point your {side} arm up higher", "give the {side} arm more lift",
        "raise the {side} arm up further than that", "the {side} hand needs to come up more"},
       {"elevate your {side} arm", "get that {side} hand up higher"}},
      {"lower_arm", false, {A::kWave, A::kRaiseArms, A::kPunch, A::kArmCircles, A::kStand, A::kWalk, A::kJog},
       {"lower your {side} arm", "keep the {side} arm lower", "{side} arm lower",
        "bring your {side} arm down a bit", "drop the {side} hand lower", "don't raise the {side} arm so high", "{side} arm down", "not so high with the {side} arm", "bring the {side} hand down", "put your {side} arm down more", "lower the {side} hand a little", "your {side} arm is too high",
        "the {side} arm should be lower", "could you lower the {side} arm slightly",
        "don't lift the {side} hand so high", "{side} arm not so high",
        "keep your {side} hand down", "bring the {side} arm down lower",
        "the {side} arm should end up lower", "less height on the {side} arm",
        "hold the {side} arm much lower", "{side} arm way lower",
        "try not to raise your {side} hand as much", "{side} hand is way too high",
        "can you drop your {side} arm slightly", "relax the {side} arm down",
        "drop your {side} arm", "the {side} arm is held up too much", "let the {side} arm fall back down",
        "stop holding your {side} arm up", "can you let the {side} hand sink lower",
        "let your {side} arm swing down naturally", "the {side} arm shouldn't be up so high",
        "put the {side} hand back down by your side", "less lift in the {side} arm",
        "take the {side} arm down a notch", "your {side} hand needs to come down",
        "the {side} arm is sticking up too much", "keep the {side} arm down low",
        "no need to hold the {side} arm up", "ease the {side} arm back down"},
       {"let your {side} arm sink", "the {side} hand should stay lower"}},
      {"other_side", false, {A::kWave, A::kPunch, A::kKick, A::kRaiseArms},
       {"use the other {limb}", "use your {side} {limb} instead", "switch to the {side} {limb}",
        "do it with the {side} {limb}", "same but with the other {limb}", "swap {limb}s", "now the {side} {limb}", "other {limb} please", "try it with your {side} {limb}", "{side} {limb} instead", "change to the opposite {limb}", "not that {limb}, the other one",
        "do the same with the other {limb}", "wrong {limb}, use the other one", "switch {limb}s",
        "use the opposite {limb} instead", "could you do it with your {side} {limb}",
        "make the {side} {limb} do it", "let the {side} {limb} do the work",
        "the other {limb} this time", "change {limb}s please", "same movement, {side} {limb}",
        "try the other {limb}", "not this {limb}, the {side} one", "flip it to the other {limb}",
        "use the {limb} on the {side} side",
        "wrong side, use the {side} {limb}", "can you switch over to the other {limb}",
        "do that again but with the {side} {limb}", "opposite {limb}", "could the other {limb} do it instead",
        "give the {side} {limb} a turn", "repeat it with the {side} {limb}", "trade {limb}s",
        "the other {limb} should be doing that", "it's supposed to be the {side} {limb}",
        "that's the wrong {limb}", "let's see it with the {side} {limb}",
        "do the move on the {side} side instead"},
       {"mirror it with your {side} {limb}", "the {side} {limb} should do it"}},
      {"faster", true, {A::kWalk, A::kJog, A::kWave, A::kSquat, A::kPunch, A::kSideStep, A::kArmCircles, A::kTurnInPlace, A::kJump},
       {"faster", "do it faster", "speed it up", "move more quickly", "go faster", "make it quicker", "hurry up", "quicker", "much faster", "a bit faster", "speed up the movement", "make the motion faster", "less slowly", "do it at a higher speed",
        "speed up", "up the tempo", "not so slow", "slightly quicker", "way faster",
        "could you do it faster", "you're too slow", "the motion should be quicker",
        "the tempo should be faster", "increase the speed", "much quicker please",
        "can we speed this up", "don't move so slowly", "make everything faster",
        "step on it", "it's dragging too much", "the whole thing is too slow", "can you move quicker",
        "play it faster", "more speed", "get through it quicker", "as fast as you can",
        "everything is happening too slowly", "less sluggish", "could the movement be sped up",
        "hurry it along"},
       {"pick up the pace", "a lot more rapidly"}},
      {"slower", true, {A::kWalk, A::kJog, A::kWave, A::kSquat, A::kPunch, A::kSideStep, A::kArmCircles, A::kTurnInPlace, A::kJump},
       {"slower", "do it slower", "slow down", "move more slowly", "take your time", "make it less rushed", "much slower", "a bit slower", "slow it down", "less quickly", "not so fast", "make the motion slower", "ease off the tempo",
        "not so quick", "slightly slower", "way slower", "could you slow it down some",
        "you're moving too fast", "the motion should be slower", "the tempo should be slower",
        "do it more slowly", "don't rush", "much slower please", "can we slow this down",
        "don't move so quickly", "make everything slower", "slower pace please", "less rushed",
        "ease up on the speed", "you're rushing it", "the whole thing is too fast", "can you move slower",
        "play it slower", "less speed", "take it slow", "drop the pace", "everything is happening too quickly",
        "could the movement be slowed down", "nice and slow", "bring the speed down",
        "you need to slow the whole thing down", "lower the tempo", "draw it out more slowly"},
       {"reduce the speed", "more leisurely"}},
      {"bigger_steps", false, {A::kWalk, A::kJog, A::kSideStep},
       {"take bigger steps", "longer steps", "make your strides longer", "step further each time", "bigger steps", "longer strides", "step out more", "take longer steps", "make each step bigger", "reach further with each foot", "bigger strides please",
        "longer stride please", "step further", "could you take longer strides",
        "your steps are too short", "don't take such small steps", "stretch out each step",
        "make the steps much longer", "we need bigger strides", "not such short steps",
        "reach out further with each step", "way longer steps", "each stride should be longer",
        "take huge steps", "try to step out further",
        "stride out", "those steps are way too tiny", "can you stretch your legs out more when you walk",
        "open up your stride", "step longer", "giant steps", "put more length into each step",
        "stop taking those little steps", "take big long strides", "walk with a longer stride",
        "each foot should land further ahead", "more distance per step"},
       {"lengthen your stride", "cover more ground with each step"}},
      {"smaller_steps", false, {A::kWalk, A::kJog, A::kSideStep},
       {"take smaller steps", "shorter steps", "make your strides shorter", "smaller steps", "take tiny steps", "shorter strides", "take little steps", "make each step smaller", "tiny steps", "keep your steps short", "baby steps",
        "shorter stride please", "could you take shorter strides", "your steps are too long",
        "don't take such big steps", "less distance with each step", "make the steps much shorter",
        "we need smaller strides", "not such long steps", "don't reach so far with your foot",
        "way shorter steps", "each stride should be shorter", "keep the strides small",
        "smaller steps please",
        "you're stepping too far", "short little steps", "don't stretch your legs out so far",
        "cut your stride down", "step shorter", "mini steps", "put less length into each step",
        "stop taking such huge strides", "keep the steps tight and short", "walk with a shorter stride",
        "don't land your foot so far ahead", "less distance per step", "can you make your steps less long"},
       {"shorten your stride", "don't step so far"}},
      {"squat_deeper", false, {A::kSquat},
       {"squat deeper", "go lower in the squat", "bend your knees more", "deeper squat", "get lower", "deeper", "squat lower", "go all the way down", "bend the knees further", "lower your body more", "a much deeper squat",
        "sink lower into the squat", "go down further", "sink your body lower",
        "don't stop so high in the squat", "the squat is too shallow", "not deep enough",
        "could you squat slightly deeper", "get down lower in the squat", "squat all the way down",
        "the squat should be deeper", "bend the knees way more in the squat",
        "go way down in the squat", "lower your body further in the squat",
        "slightly deeper in the squat", "your squat should go lower", "more depth in the squat",
        "drop lower in the squat", "sit deeper into it", "the squat isn't low enough",
        "can you go further down when you squat", "more knee bend at the bottom",
        "go as low as you can in the squat", "don't stop halfway down", "sink down more at the bottom",
        "lower squat", "stop cutting the squat short", "take the squat further down", "a full deep squat",
        "really sit down into the squat"},
       {"sink further down", "drop down more"}},
      {"squat_shallower", false, {A::kSquat},
       {"don't squat so deep", "shallower squat", "bend your knees less", "squat less deep", "stay higher in the squat", "not so deep", "less deep", "squat higher", "bend the knees only a little", "keep your body higher", "a lighter squat",
        "not so low in the squat", "smaller squat", "only squat halfway", "the squat is too deep",
        "could you squat slightly less", "don't sink so low in the squat", "don't drop down so low",
        "don't bend the knees so much", "less depth in the squat", "the squat should be shallower",
        "only go part of the way down", "just squat slightly", "stop higher in the squat",
        "squat down slightly less", "barely bend your knees",
        "come back up before you get that low", "less knee bend at the bottom", "only dip down a little",
        "a quarter squat", "ease off on the depth of the squat", "not such a deep squat",
        "go less far down in the squat", "keep the squat shallow", "no need to go all the way down",
        "a smaller bend in the knees", "don't sit so deep in the squat"},
       {"only a half squat", "don't go down as far"}},
      {"jump_higher", false, {A::kJump},
       {"jump higher", "higher jumps", "jump up more", "leap higher", "get more height on the jump", "higher", "jump much higher", "bigger jumps", "push off harder and jump higher", "get higher off the ground", "jump a lot higher",
        "more height on the jump", "jump way higher", "could you jump slightly higher",
        "spring higher", "your jump is too low", "don't jump so low", "the jumps should go higher",
        "higher jump please", "leap up more", "launch yourself higher",
        "explode up higher on the jump", "put more height into each jump",
        "jump higher off the floor", "get your feet higher off the ground when jumping",
        "jump up way more",
        "jump up as high as you can", "bounce higher", "that jump isn't high enough",
        "can you get further off the ground", "a taller jump", "hop higher", "really fly up on the jump",
        "stop doing such small jumps", "crouch down more and then jump up higher",
        "reach for the ceiling when you jump", "more lift on the jump", "the jump barely leaves the ground",
        "jump up higher than that"},
       {"spring up further", "more air on the jump"}},
      {"turn_left", false, {A::kWalk, A::kTurnInPlace, A::kStand},
       {"turn left", "turn to the left", "face left", "rotate to your left", "turn towards the left", "left turn", "turn your body left", "face to the left", "go left", "rotate left", "turn around to the left",
        "rotate your body to the left", "turn left more", "could you turn left slightly",
        "face more to the left", "please turn left", "turn slightly to the left",
        "swing around to the left", "end up facing left", "rotate toward the left",
        "turn the whole body left", "left turn please", "turn your chest to the left",
        "face toward the left",
        "make a left", "take a left", "hang a left", "can you turn toward your left side",
        "point your whole body to the left", "finish pointing to the left", "change direction to the left",
        "twist your whole body to the left", "make a quarter turn to the left", "wheel around to the left",
        "do a left turn here", "turn so you face your left", "you should be turning left here"},
       {"spin to the left", "pivot left"}},
      {"turn_right", false, {A::kWalk, A::kTurnInPlace, A::kStand},
       {"turn right", "turn to the right", "face right", "rotate to your right", "turn towards the right", "right turn", "turn your body right", "face to the right", "go right", "rotate right", "turn around to the right",
        "rotate your body to the right", "turn right more", "could you turn right slightly",
        "face more to the right", "please turn right", "turn slightly to the right",
        "swing around to the right", "end up facing right", "rotate toward the right",
        "turn the whole body right", "right turn please", "turn your chest to the right",
        "face toward the right",
        "make a right", "take a right", "hang a right", "can you turn toward your right side",
        "point your whole body to the right", "finish pointing to the right", "change direction to the right",
        "twist your whole body to the right", "make a quarter turn to the right", "wheel around to the right",
        "do a right turn here", "turn so you face your right", "you should be turning right here"},
       {"spin to the right", "pivot right"}},
      {"lean_forward", false, {A::kStand, A::kWalk, A::kBow, A::kSquat},
       {"lean forward", "bend forward more", "lean further forward", "tilt your upper body forward", "bow deeper", "lean more forward", "bend over more", "lean your chest forward", "tip forward", "bend at the waist", "put your weight forward",
        "lean forward more", "bend your upper body forward", "hunch forward", "more forward lean",
        "tilt your chest forward", "could you lean forward slightly",
        "you're standing too straight", "don't stand so upright", "bring your chest forward",
        "bend over further", "lean way forward", "your back should tilt forward more",
        "lean forward from the waist", "fold forward at the waist",
        "the upper body should lean forward more", "pitch your chest forward",
        "your torso is too vertical", "angle your torso forward",
        "can you bring your upper body over your toes", "more of a forward tilt",
        "drop your chest toward the ground", "let your body tip over forward", "lean over a lot more",
        "you're too straight up, lean over", "lean your torso out in front",
        "not so upright, tip the chest forward"},
       {"hunch over", "incline your torso forwards"}},
      {"stand_straighter", false, {A::kStand, A::kWalk, A::kBow},
       {"stand up straighter", "straighten your back", "don't lean forward", "keep your back straight", "stand tall", "straighter", "stand up tall", "don't bend forward", "no leaning", "straighten up", "keep your body straight",
        "stand more upright", "don't lean so much", "not so bent over", "stop bending over",
        "keep your torso upright", "could you straighten your back slightly",
        "you're leaning too far forward", "stand up straight", "keep your upper body vertical",
        "don't bend at the waist so much", "the back should be straighter", "no bending forward",
        "pull your shoulders back and stand tall",
        "chest up", "get your back upright", "head up and shoulders back", "can you be more upright",
        "the torso should be more vertical", "tilt your body back to upright",
        "bring your upper body back up straight", "straighten out your spine", "stop leaning over",
        "your back is bent too far forward"},
       {"upright posture please", "less of a forward lean"}},
      {"kick_higher", false, {A::kKick},
       {"kick higher", "higher kick", "raise the kick", "kick up higher", "lift your leg higher when kicking", "kick much higher", "a higher kick please", "bring your leg up more when kicking", "kick up more", "more height on the kick", "a bigger kick",
        "kick way higher", "get the leg up higher on the kick", "could you kick slightly higher",
        "the kick is too low", "don't kick so low", "lift your foot higher when you kick",
        "kick up to head height", "the kick should be higher", "swing the leg higher on the kick",
        "kick your foot up more", "much higher kick", "the kicking leg should go higher",
        "aim the kick higher", "higher with the kick please", "kick as high as you can",
        "raise your leg more on the kick",
        "kick above your waist", "that kick isn't high enough", "can you get more height when you kick",
        "more lift in the kick", "a taller kick", "the kick barely leaves the floor",
        "the kicking foot should reach way up", "high kicks", "kick to chest height",
        "reach way up with the kick", "kick upward more", "stretch your leg up more on the kick",
        "send your foot up high when you kick", "bigger leg lift when you kick", "not such a low kick"},
       {"a loftier kick", "get the foot up higher"}},
      {"arms_wider", false, {A::kRaiseArms, A::kArmCircles, A::kJump, A::kStand, A::kSquat},
       {"spread your arms wider", "arms wider", "hold your arms further out", "open your arms more", "wider arms", "wider", "arms out wider", "spread the arms out more", "keep your arms wide", "open up your arms", "widen your arms",
        "spread your arms out more", "arms further from your body", "don't keep your arms so close",
        "your arms are too close to your body", "could you widen your arms slightly",
        "hold the arms out to the sides more", "open the arms wider", "spread the arms way out",
        "keep the arms away from your body", "wider with the arms", "much wider arms",
        "not so narrow with the arms", "the arms should be wider apart",
        "extend your arms out wider",
        "give your arms more room", "arms apart more", "your arms are tucked in too much",
        "don't hug your body with your arms", "can you move your arms further apart",
        "let your arms spread out like wings", "flare your arms out", "a wider arm position",
        "take your arms further out sideways", "arms wide open", "the arms should stick out more to the sides"},
       {"stretch the arms out to the sides", "more distance between your arms and body"}},
      {"earlier", true, {A::kWave, A::kKick, A::kBow, A::kRaiseArms, A::kStand},
       {"do it earlier", "start sooner", "earlier", "begin earlier", "don't wait so long", "sooner", "do it sooner", "start the movement earlier", "begin sooner", "don't delay", "earlier please",
        "start it earlier", "begin the movement sooner", "don't wait as long before starting",
        "less waiting at the start", "could you start slightly earlier",
        "shorter pause before the movement", "go sooner", "start the action earlier in the clip",
        "it should begin earlier", "no delay at the start", "it starts too late",
        "skip the wait at the beginning", "do it earlier in the clip", "get going sooner",
        "begin right away",
        "go straight into the move", "too much waiting before it starts", "get to it sooner",
        "bring it forward in the timing", "don't hang around at the start", "less standing around first",
        "can it happen sooner", "the movement comes in too late", "trim the idle time at the start",
        "make it happen earlier on", "no waiting just start", "make the move happen near the start",
        "an earlier start", "don't leave it so late", "have the action come in earlier",
        "begin the move almost at once"},
       {"start it right away", "move the action forward in time"}},
      {"later", true, {A::kWave, A::kKick, A::kBow, A::kRaiseArms, A::kStand},
       {"do it later", "start later", "later", "wait a bit before starting", "delay it", "start it later", "begin later", "wait longer before starting", "do it after a pause", "not so soon", "start the movement later",
        "start the action later in the clip", "begin the movement slightly later",
        "wait some time first", "don't start so soon", "it starts too early",
        "could you start slightly later", "longer pause before the movement",
        "hold off before starting", "delay the start", "it should begin later",
        "pause first, then do it", "do it later in the clip", "wait longer at the beginning",
        "stand there longer before you start", "add some delay before the movement",
        "push it back a little", "shift the action to later", "don't go right away",
        "the movement comes in too early", "make it happen later on", "can the move come a bit later",
        "a later start", "put the action further into the clip", "let some time pass before you go",
        "hold your horses before starting", "save the move for later in the clip",
        "take a beat before starting"},
       {"hold off a moment first", "postpone the movement"}},
      {"keep_arms_still", false, {A::kWalk, A::kJog, A::kJump, A::kSquat, A::kSideStep},
       {"keep your arms still", "don't swing your arms", "arms still", "no arm movement", "keep the arms at your sides", "still arms", "no arm swing", "don't move your arms", "arms at your sides", "keep the arms quiet", "let the arms hang still",
        "stop swinging your arms", "keep your arms by your sides", "don't move the arms at all",
        "arms should stay still", "leave the arms still", "hold your arms still",
        "no swinging of the arms", "could you keep your arms from moving",
        "let your arms hang at your sides", "the arms shouldn't move", "freeze your arms",
        "keep both arms still at your sides", "the arms should be motionless",
        "no arm motion please", "too much arm swing", "keep your arms relaxed and still",
        "your arms should not be swinging", "let your arms just hang", "keep your hands at your sides",
        "can your arms stay put", "pin your arms to your sides", "leave the arms out of it",
        "the arms are moving around too much", "arms dead still", "hands stay by your sides the whole time",
        "don't let the arms swing back and forth", "move without using your arms",
        "arms by your sides, not moving"},
       {"hold the arms motionless", "stop moving your arms around"}},
  };
  return *kTable;
}

// "{limb}s" is the plural ("swap {limb}s"): "feet", not "foots". absl's
// StrReplaceAll prefers the longer key at a position, so it wins over "{limb}".
std::string Fill(const std::string& tmpl, Side side, const char* limb, const ActionWords& action = {}) {
  const std::string plural = std::string(limb) == "foot" ? "feet" : absl::StrCat(limb, "s");
  return absl::StrReplaceAll(tmpl, {{"{side}", SideName(side)},
                                    {"{limb}s", plural},
                                    {"{limb}", limb},
                                    {"{noun}", action.noun},
                                    {"{ing}", action.ing}});
}

// Casing and punctuation vary the way people type.
std::string Decorate(std::string s, Rng& rng) {
  const double r = rng.Uniform();
  if (r < 0.3) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  const double q = rng.Uniform();
  if (q < 0.25) s += ".";
  else if (q < 0.3) s += "!";
  return s;
}

}  // namespace

const std::vector<EditFamily>& AllEditFamilies() { return Table(); }

absl::StatusOr<int> EditFamilyIndex(const std::string& name) {
  for (size_t i = 0; i < Table().size(); ++i)
    if (Table()[i].name == name) return static_cast<int>(i);
  return absl::NotFoundError(absl::StrFormat("unknown edit family '%s'", name));
}

namespace {

// The k-th of the family's training phrasings followed by its extras (one
// draw either way, so that without extras nothing changes).
const std::string& DrawTemplate(const EditFamily& fam, bool use_held_out, const ExtraPhrasings* extra, Rng& rng,
                                int* index) {
  if (use_held_out) {
    *index = rng.Int(static_cast<int>(fam.held_out_phrasings.size()));
    return fam.held_out_phrasings[*index];
  }
  const std::vector<std::string>* more = nullptr;
  if (extra)
    if (auto it = extra->find(fam.name); it != extra->end()) more = &it->second;
  const int base = static_cast<int>(fam.phrasings.size());
  *index = rng.Int(base + (more ? static_cast<int>(more->size()) : 0));
  return *index < base ? fam.phrasings[*index] : (*more)[*index - base];
}

std::set<std::string> ContentWords(const std::string& phrasing) {
  static const std::set<std::string> kFillers = {"it", "the", "your", "a", "please", "to", "of",
                                                 "with", "on", "each", "you", "do"};
  std::set<std::string> words;
  for (absl::string_view w :
       absl::StrSplit(absl::AsciiStrToLower(phrasing), absl::ByAnyChar(" ,"), absl::SkipEmpty()))
    if (!kFillers.count(std::string(w))) words.insert(std::string(w));
  return words;
}

}  // namespace

bool NearlyMatchesHeldOut(const std::string& phrasing, std::string* which) {
  const std::set<std::string> pw = ContentWords(phrasing);
  for (const EditFamily& fam : Table())
    for (const std::string& h : fam.held_out_phrasings) {
      bool near = phrasing.find(h) != std::string::npos;
      if (!near && pw.size() >= 3) {
        const std::set<std::string> hw = ContentWords(h);
        std::set<std::string> all = pw;
        all.insert(hw.begin(), hw.end());
        const size_t shared = pw.size() + hw.size() - all.size();
        near = 10 * shared >= 6 * all.size();
      }
      if (near) {
        if (which) *which = h;
        return true;
      }
    }
  return false;
}

absl::StatusOr<ExtraPhrasings> ReadFamilyTexts(const std::string& path, const std::string& what) {
  std::ifstream f(path);
  if (!f) return absl::NotFoundError(absl::StrFormat("cannot read the %ss file %s", what, path));
  nlohmann::json j = nlohmann::json::parse(f, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object())
    return absl::InvalidArgumentError(absl::StrFormat("%s: not a JSON object of family -> [%s]", path, what));
  ExtraPhrasings out;
  for (const auto& [name, list] : j.items()) {
    if (!EditFamilyIndex(name).ok())
      return absl::InvalidArgumentError(absl::StrFormat("%s: unknown edit family '%s'", path, name));
    if (!list.is_array()) return absl::InvalidArgumentError(absl::StrFormat("%s: '%s' is not a list", path, name));
    std::vector<std::string>& texts = out[name];
    for (const auto& t : list) {
      if (!t.is_string() || t.get<std::string>().empty())
        return absl::InvalidArgumentError(absl::StrFormat("%s: '%s' holds an empty or non-string %s", path, name, what));
      texts.push_back(t.get<std::string>());
    }
  }
  return out;
}

absl::StatusOr<ExtraPhrasings> ReadExtraPhrasings(const std::string& path, std::vector<std::string>* dropped) {
  absl::StatusOr<ExtraPhrasings> all = ReadFamilyTexts(path, "phrasing");
  if (!all.ok()) return all.status();
  ExtraPhrasings out;
  for (const auto& [name, list] : *all)
    for (const std::string& tmpl : list) {
      std::string held;
      if (NearlyMatchesHeldOut(tmpl, &held)) {
        if (dropped) dropped->push_back(absl::StrFormat("%s: '%s' (held out: '%s')", name, tmpl, held));
        continue;
      }
      out[name].push_back(tmpl);
    }
  return out;
}

ActionWords WordsForAction(const std::string& name) {
  static const std::map<std::string, ActionWords, std::less<>> kWords = {
      {"walk", {"walk", "walking"}},
      {"jog", {"jog", "jogging"}},
      {"stand", {"stance", "standing"}},
      {"wave", {"wave", "waving"}},
      {"raise_arms", {"arm raise", "raising your arms"}},
      {"squat", {"squat", "squatting"}},
      {"jump", {"jump", "jumping"}},
      {"kick", {"kick", "kicking"}},
      {"punch", {"punch", "punching"}},
      {"turn_in_place", {"turn", "turning"}},
      {"side_step", {"side step", "stepping sideways"}},
      {"bow", {"bow", "bowing"}},
      {"arm_circles", {"arm circles", "circling your arms"}},
  };
  absl::string_view n = name;
  // `data sources` names: NNNNN-ACTION[+UPPER][+free_arms][-mirrored].npz.
  if (const size_t dash = n.find('-'); dash != absl::string_view::npos &&
      std::all_of(n.begin(), n.begin() + dash, [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
    n.remove_prefix(dash + 1);
  n = n.substr(0, n.find_first_of("+-."));
  const auto it = kWords.find(n);
  return it == kWords.end() ? ActionWords{} : it->second;
}

std::string PhraseEdit(int family, bool use_held_out, Side side, const std::string& limb, Rng& rng,
                       const ExtraPhrasings* extra, int* phrasing, const std::string& action) {
  const EditFamily& fam = Table()[family];
  const char* word = limb == "leg" ? (rng.Chance(0.5) ? "leg" : "foot") : (rng.Chance(0.5) ? "arm" : "hand");
  int k = 0;
  const std::string& tmpl = DrawTemplate(fam, use_held_out, extra, rng, &k);
  if (phrasing) *phrasing = k;
  return Decorate(Fill(tmpl, side, word, WordsForAction(action)), rng);
}

std::vector<std::string> TrainingWordings(int family) {
  std::vector<std::string> out;
  for (const std::string& tmpl : Table()[family].phrasings)
    for (Side side : {Side::kLeft, Side::kRight})
      for (const char* limb : {"arm", "hand", "leg", "foot"}) out.push_back(Fill(tmpl, side, limb));
  return out;
}

EditInstance MakeEdit(int family, bool use_held_out, Rng& rng, const ExtraPhrasings* extra) {
  const EditFamily& fam = Table()[family];
  EditInstance e;
  e.family = family;
  const Action action = rng.Pick(fam.actions);
  ActionParams s = RandomParams(action, rng);
  const std::string& name = fam.name;
  Side phrase_side = s.side;
  const char* limb = action == A::kKick ? (rng.Chance(0.5) ? "leg" : "foot")
                                        : (rng.Chance(0.5) ? "arm" : "hand");
  ActionParams t;
  if (name == "raise_arm" || name == "lower_arm") {
    const bool raise = name == "raise_arm";
    Side side = s.side;
    if (action == A::kRaiseArms && s.both_sides) side = rng.Chance(0.5) ? Side::kLeft : Side::kRight;
    if (action == A::kArmCircles) side = rng.Chance(0.5) ? Side::kLeft : Side::kRight;
    s.raise_side = side;
    phrase_side = side;
    if (action == A::kStand) {
      double& src = side == Side::kLeft ? s.raise_left : s.raise_right;
      t = s;
      double& tgt = side == Side::kLeft ? t.raise_left : t.raise_right;
      if (raise) tgt = rng.Uniform(1.2, 1.7);
      else src = rng.Uniform(1.2, 1.7);
    } else if (action == A::kWalk || action == A::kJog) {
      // Walking with one arm held up (target of a raise, source of a lowering).
      const double held = rng.Uniform(0.8, 1.6);
      if (!raise) s.arm_raise = held;
      t = s;
      t.arm_raise = raise ? held : 0.0;
    } else {
      if (action == A::kRaiseArms) s.amplitude = raise ? rng.Uniform(0.75, 0.95) : rng.Uniform(1.1, 1.25);
      t = s;
      const double amount = rng.Uniform(0.4, 0.7);
      t.arm_raise = raise ? amount : -amount;
    }
  } else if (name == "other_side") {
    t = s;
    t.side = Other(s.side);
    t.raise_side = t.side;
    phrase_side = t.side;
  } else if (name == "faster" || name == "slower") {
    t = s;
    const double f = name == "faster" ? rng.Uniform(1.4, 1.8) : rng.Uniform(0.55, 0.7);
    t.tempo = s.tempo * f;
    t.duration = s.duration / f;  // non-cyclic actions play out in less/more time
  } else if (name == "bigger_steps" || name == "smaller_steps") {
    t = s;
    t.step_length *= name == "bigger_steps" ? rng.Uniform(1.35, 1.6) : rng.Uniform(0.5, 0.7);
  } else if (name == "squat_deeper") {
    s.squat_depth = rng.Uniform(0.9, 1.7);
    t = s;
    t.squat_depth += rng.Uniform(0.45, 0.7);
  } else if (name == "squat_shallower") {
    s.squat_depth = rng.Uniform(1.5, 2.3);
    t = s;
    t.squat_depth -= rng.Uniform(0.5, 0.8);
  } else if (name == "jump_higher") {
    s.jump_height = rng.Uniform(0.1, 0.2);
    t = s;
    t.jump_height *= rng.Uniform(1.8, 2.5);
  } else if (name == "turn_left" || name == "turn_right") {
    const double dir = name == "turn_left" ? 1.0 : -1.0;
    if (action == A::kTurnInPlace) s.turn = -dir * rng.Uniform(1.2, 2.5);  // turns the other way
    else s.turn = 0;
    t = s;
    t.turn = dir * rng.Uniform(1.2, 2.2);
    if (action != A::kWalk) t.tempo = std::max(t.tempo, 1.2);
    if (action == A::kTurnInPlace) s.tempo = t.tempo;
  } else if (name == "lean_forward") {
    t = s;
    t.lean = action == A::kBow ? rng.Uniform(0.3, 0.5) : rng.Uniform(0.3, 0.55);
  } else if (name == "stand_straighter") {
    s.lean = rng.Uniform(0.3, 0.55);
    t = s;
    t.lean = action == A::kBow ? -0.4 * s.lean : 0.0;
  } else if (name == "kick_higher") {
    s.kick_height = rng.Uniform(0.7, 1.0);
    t = s;
    t.kick_height += rng.Uniform(0.45, 0.7);
  } else if (name == "arms_wider") {
    if (action == A::kRaiseArms) s.both_sides = true;
    t = s;
    t.arm_spread = rng.Uniform(0.5, 0.8);
  } else if (name == "earlier" || name == "later") {
    if (action == A::kStand) {  // a stand with a held arm raise as the event
      (s.side == Side::kLeft ? s.raise_left : s.raise_right) = rng.Uniform(1.2, 1.6);
    }
    s.onset = name == "earlier" ? rng.Uniform(0.4, 0.5) : rng.Uniform(0.05, 0.15);
    s.event_length = std::min(s.event_length, 0.4);
    t = s;
    t.onset = name == "earlier" ? s.onset - rng.Uniform(0.28, 0.35) : s.onset + rng.Uniform(0.28, 0.35);
  } else if (name == "keep_arms_still") {
    t = s;
    t.arm_swing = 0.0;
  } else {
    t = s;
  }
  e.source = s;
  e.target = t;
  e.held_out_phrasing = use_held_out;
  const std::string& tmpl = DrawTemplate(fam, use_held_out, extra, rng, &e.phrasing);
  e.instruction = Decorate(Fill(tmpl, phrase_side, limb, WordsForAction(ActionName(action))), rng);
  return e;
}

}  // namespace motionedit::data

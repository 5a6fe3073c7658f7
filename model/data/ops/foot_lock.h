// Contact-aware clean-up after an edit operator: where the feet stand on the
// floor, and a two-bone leg IK that keeps a planted foot where it was planted
// (lowering the pelvis where a leg cannot reach), so an edited motion does not
// skate. Pure functions; thread-safe.
#ifndef MOTIONEDIT_MODEL_DATA_OPS_FOOT_LOCK_H_
#define MOTIONEDIT_MODEL_DATA_OPS_FOOT_LOCK_H_

#include <array>
#include <cstdint>
#include <vector>

#include "model/data/ops/posed.h"

namespace motionedit::data::ops {

// Per side (0 = left, 1 = right), per frame: 1 where that foot is planted.
using FootContacts = std::array<std::vector<uint8_t>, 2>;

// The lowest height any foot joint reaches in the clip (the floor).
double FloorHeight(const PosedMotion& m);
// A foot is planted when its ball (foot joint) is within 5 cm of the floor
// and moves slower than 0.45 m/s.
FootContacts FindContacts(const PosedMotion& m);
// Share of frames with at least one foot planted.
double ContactShare(const FootContacts& c);

// Where each ankle must be, per side and frame (used where `active`).
struct AnkleTargets {
  std::array<std::vector<uint8_t>, 2> active;
  std::array<std::vector<motion::Vec3>, 2> position;
};

// Plants the feet of `m` during `contacts` (same length as m): within each
// contact run the ankle keeps the ground position it has at the run's first
// frame, and the height `heights` gives per frame (m's own ankle heights when
// null; e.g. the source's, when an operator moved the pelvis down).
AnkleTargets PlantedAnkles(const PosedMotion& m, const FootContacts& contacts, const PosedMotion* heights = nullptr);

// Moves the legs of `m` so the ankles reach the targets (hip and knee by
// two-bone IK in the leg's plane, the ankle's world orientation kept), with
// the correction faded in and out over `blend` frames around each run. Where
// a leg is too short, the pelvis is lowered (smoothly) first. Returns the
// largest distance, metres, by which a target was still missed.
double ReachAnkleTargets(PosedMotion& m, const AnkleTargets& targets, int blend = 4);

// Largest horizontal distance, metres, a planted foot's ball moves during one
// of `contacts`' runs in `m` (how much it skates).
double MaxPlantedSlide(const PosedMotion& m, const FootContacts& contacts);

}  // namespace motionedit::data::ops

#endif  // MOTIONEDIT_MODEL_DATA_OPS_FOOT_LOCK_H_

// Floor contact of a feature sequence, and re-anchoring an edit to its
// source's floor (docs/motion-representation.md, "Root height drift").
//
// The feature stores the root height as a per-frame change (the MotionFix/TMED
// layout), so a generated motion's height is a running sum and a small bias
// per frame becomes a body that floats up or sinks over a clip. The foot
// positions tell where the floor is: on every frame where the lowest foot
// joint is planted (slow, and near the lowest foot height of the frames
// around it, which leaves out the top of a jump) it should stand where the
// source's planted feet stand. AnchorToFloor measures how far it is off on
// those frames, smooths that error over time (it corrects drift, not the
// motion's own detail), bridges the frames in between (a jump keeps its
// height above its take-off and landing) and shifts the root height by it.
// Frame 0's height is stored whole, not as a change, so it carries no drift:
// where its feet are not seen planted it is kept as it is.
//
// Pure functions; thread-safe.
#ifndef MOTIONEDIT_MODEL_MOTION_FLOOR_CONTACT_H_
#define MOTIONEDIT_MODEL_MOTION_FLOOR_CONTACT_H_

#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "model/motion/features.h"

namespace motionedit::motion {

struct FloorContactOptions {
  double max_speed = 0.5;           // m/s: a planted foot joint moves slower over the ground
  double max_vertical_speed = 1.0;  // m/s: and slower up or down (drift moves it a little)
  double window_s = 0.5;      // the frames around a frame that set its local lowest foot height
  double margin = 0.05;       // m: a planted foot is at most this far above that lowest height
  double smooth_s = 0.3;      // the height error is averaged over this span of planted frames
};

// Per frame: the height of the lowest foot joint (ankles and feet, world z,
// metres) and whether it is planted.
struct FootContacts {
  std::vector<double> height;
  std::vector<bool> planted;
  int num_planted() const;
};

absl::StatusOr<FootContacts> FindFootContacts(const Features& features, const FloorContactOptions& options = {});

// The median lowest-foot height over the planted frames: the floor the motion
// stands on (in the features' own height frame); nullopt when no frame is
// planted.
absl::StatusOr<std::optional<double>> FloorHeight(const Features& features, const FloorContactOptions& options = {});

// Shifts the root height of `features` (channel 2: frame 0's absolute height
// and the later per-frame changes) so that its planted feet stand at `floor`.
// Returns the largest shift applied to a frame, metres (0 and unchanged
// features when no frame is planted).
absl::StatusOr<double> AnchorToFloor(Features* features, double floor, const FloorContactOptions& options = {});

}  // namespace motionedit::motion

#endif  // MOTIONEDIT_MODEL_MOTION_FLOOR_CONTACT_H_

// AMASS-style motion files (.npz).
//
// Read: `poses` N x C axis-angle with C in {66, 72, 156, 165} (SMPL, SMPL with
// hands as 2 joints, SMPL+H, SMPL-X); the first 66 columns (root + 21 body
// joints) are used. `trans` N x 3 (metres, world z-up). Frame rate from
// `mocap_framerate` or `mocap_frame_rate` (0-d or one element). Every other key
// (gender, betas, dmpls, joints, ...) is ignored and never parsed.
//
// Write: `poses` N x 66, `trans` N x 3, `mocap_framerate` (0-d float64) and
// `joints` N x 22 x 3 world joint positions computed by forward kinematics with
// the given skeleton, all float64, plus optional extra arrays.
//
// Pure functions apart from the named file; thread-safe.
#ifndef MOTIONEDIT_MODEL_MOTION_AMASS_NPZ_H_
#define MOTIONEDIT_MODEL_MOTION_AMASS_NPZ_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "model/motion/motion.h"
#include "model/io/npz.h"
#include "model/motion/skeleton.h"

namespace motionedit::motion {

struct AmassReadOptions {
  // Frame rate used when neither frame-rate key is present; 0 makes a missing
  // key an error.
  double default_fps = 0.0;
};

// Builds a motion from an open archive; errors name the archive, the key and
// the expected vs actual shape. The result is validated (ValidateMotion).
absl::StatusOr<Motion> MotionFromAmassNpz(const io::NpzReader& npz,
                                          const AmassReadOptions& options = {});
// Opens `path` and calls MotionFromAmassNpz.
absl::StatusOr<Motion> ReadAmassNpz(const std::string& path,
                                    const AmassReadOptions& options = {});

struct AmassWriteOptions {
  bool compressed = false;           // np.savez_compressed layout
  std::vector<io::NpzMember> extra;      // more arrays; must not reuse the standard keys
};

// Validates the motion and writes the file (atomically).
absl::Status WriteAmassNpz(const std::string& path, const Motion& motion,
                           const Skeleton& skeleton, const AmassWriteOptions& options = {});

}  // namespace motionedit::motion

#endif  // MOTIONEDIT_MODEL_MOTION_AMASS_NPZ_H_

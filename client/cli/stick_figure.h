// Stick figures of motions: world joint positions (z-up, metres) projected by a
// fixed orthographic camera and drawn onto a Cairo context. Bones are lines
// from each joint to its parent (kJointParents), joints are dots, and the side
// and front views draw the floor (z = 0) as a ground line.
//
// JointTrack and PanelCamera are immutable values once built (safe to share
// across threads); the drawing functions draw on the caller's cairo_t, which
// must not be used by another thread at the same time.
#ifndef MOTIONEDIT_CLIENT_CLI_STICK_FIGURE_H_
#define MOTIONEDIT_CLIENT_CLI_STICK_FIGURE_H_

#include <cairo.h>

#include <array>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "model/motion/motion.h"
#include "model/motion/rotation.h"
#include "model/motion/skeleton.h"

namespace motionedit::cli {

using JointPositions = std::array<motion::Vec3, motion::kNumJoints>;

// World joint positions of every frame of one motion.
struct JointTrack {
  double fps = 30.0;
  std::vector<JointPositions> frames;  // at least one frame

  int num_frames() const { return static_cast<int>(frames.size()); }
  // The frame nearest to normalised time t in [0, 1] (0 = first, 1 = last), so
  // that motions of different lengths can be shown side by side.
  const JointPositions& AtNormalizedTime(double t) const;
};

// Forward kinematics of every frame; errors name the offending field (from
// ValidateMotion).
absl::StatusOr<JointTrack> JointTrackFromMotion(const motion::Skeleton& skeleton,
                                                const motion::Motion& motion);

// Where the camera looks from. Heading 0 faces world -y with the subject's left
// at +x (docs/motion-representation.md).
enum class View {
  kSide,   // from the subject's right (world -x): forward is to the right, z up
  kFront,  // from in front (world -y): the subject's left is to the right, z up
  kTop,    // from above: forward is to the right, the subject's left up
};

// "side", "front", "top"; InvalidArgument naming the value otherwise.
absl::StatusOr<View> ParseView(std::string_view name);

// An orthographic camera fixed for a whole render: one scale and offset for
// every frame of every motion, so that all of them fit in a width x height
// panel with a margin, centred. Pixel coordinates have their origin at the
// panel's top-left corner, y down.
class PanelCamera {
 public:
  struct Pixel {
    double x = 0, y = 0;
  };

  // Fits all frames of all `tracks` (at least one; the floor too in the side
  // and front views). Width and height must be positive.
  static PanelCamera Fit(View view, const std::vector<const JointTrack*>& tracks, int width,
                         int height);

  View view() const { return view_; }
  int width() const { return width_; }
  int height() const { return height_; }
  Pixel ToPixel(const motion::Vec3& world) const;

 private:
  PanelCamera() = default;
  View view_ = View::kSide;
  int width_ = 0, height_ = 0;
  double scale_ = 1;  // pixels per metre
  double offset_x_ = 0, offset_y_ = 0;
};

struct Rgb {
  double r = 0, g = 0, b = 0;  // each in [0, 1]
};

inline constexpr Rgb kPanelBackground{1, 1, 1};      // white
inline constexpr Rgb kGroundLine{0.55, 0.55, 0.55};  // mid grey

// How one figure is drawn. Sizes are in pixels.
struct FigureStyle {
  Rgb colour;
  double line_width = 2;
  double joint_radius = 2.2;
};

// Styles scaled to a panel size, with the given colour.
FigureStyle DefaultFigureStyle(const PanelCamera& camera, Rgb colour);

// Fills the panel (0, 0)-(width, height) of the current user space white and
// draws the ground line (side and front views; the top view has none).
void DrawPanelBackground(cairo_t* cr, const PanelCamera& camera);

// Draws one pose: a line from each joint to its parent, a dot on each joint.
void DrawStickFigure(cairo_t* cr, const PanelCamera& camera, const JointPositions& joints,
                     const FigureStyle& style);

}  // namespace motionedit::cli

#endif  // MOTIONEDIT_CLIENT_CLI_STICK_FIGURE_H_

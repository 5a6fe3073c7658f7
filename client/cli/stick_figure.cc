#include "client/cli/stick_figure.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "absl/strings/str_format.h"
#include "model/motion/kinematics.h"

namespace motionedit::cli {
namespace {

using motion::kJointParents;
using motion::kNumJoints;
using motion::Vec3;

constexpr double kMinExtentMetres = 0.1;  // a motion that is a single point still gets a scale

// The view's 2D coordinates of a world point: (right, up) on the screen.
void Project(View view, const Vec3& p, double* u, double* v) {
  switch (view) {
    case View::kSide:
      *u = -p.y, *v = p.z;
      return;
    case View::kFront:
      *u = p.x, *v = p.z;
      return;
    case View::kTop:
      *u = -p.y, *v = p.x;
      return;
  }
}

bool HasGround(View view) { return view != View::kTop; }

}  // namespace

const JointPositions& JointTrack::AtNormalizedTime(double t) const {
  const int last = num_frames() - 1;
  const double clamped = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
  return frames[static_cast<size_t>(std::lround(clamped * last))];
}

absl::StatusOr<JointTrack> JointTrackFromMotion(const motion::Skeleton& skeleton,
                                                const motion::Motion& motion) {
  absl::StatusOr<std::vector<double>> positions = motion::ForwardKinematics(skeleton, motion);
  if (!positions.ok()) return positions.status();
  JointTrack track;
  track.fps = motion.fps;
  track.frames.resize(static_cast<size_t>(motion.num_frames));
  for (int f = 0; f < motion.num_frames; ++f)
    for (int j = 0; j < kNumJoints; ++j) {
      const double* p = &(*positions)[(static_cast<size_t>(f) * kNumJoints + j) * 3];
      track.frames[f][j] = {p[0], p[1], p[2]};
    }
  return track;
}

absl::StatusOr<View> ParseView(std::string_view name) {
  if (name == "side") return View::kSide;
  if (name == "front") return View::kFront;
  if (name == "top") return View::kTop;
  return absl::InvalidArgumentError(
      absl::StrFormat("unknown view '%s' (expected side, front or top)", std::string(name)));
}

PanelCamera PanelCamera::Fit(View view, const std::vector<const JointTrack*>& tracks, int width,
                             int height) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf;
  for (const JointTrack* track : tracks)
    for (const JointPositions& frame : track->frames)
      for (const Vec3& p : frame) {
        double u = 0, v = 0;
        Project(view, p, &u, &v);
        u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
      }
  if (!(u0 <= u1)) u0 = u1 = 0;  // no frames: a camera at the origin
  if (!(v0 <= v1)) v0 = v1 = 0;
  if (HasGround(view)) v0 = std::min(v0, 0.0), v1 = std::max(v1, 0.0);  // keep the floor in view
  const double extent_u = std::max(u1 - u0, kMinExtentMetres);
  const double extent_v = std::max(v1 - v0, kMinExtentMetres);
  const double margin = std::max(4.0, 0.08 * std::min(width, height));
  const double usable_w = std::max(1.0, width - 2 * margin);
  const double usable_h = std::max(1.0, height - 2 * margin);

  PanelCamera camera;
  camera.view_ = view;
  camera.width_ = width;
  camera.height_ = height;
  camera.scale_ = std::min(usable_w / extent_u, usable_h / extent_v);
  camera.offset_x_ = 0.5 * width - 0.5 * (u0 + u1) * camera.scale_;
  camera.offset_y_ = 0.5 * height + 0.5 * (v0 + v1) * camera.scale_;
  return camera;
}

PanelCamera::Pixel PanelCamera::ToPixel(const Vec3& world) const {
  double u = 0, v = 0;
  Project(view_, world, &u, &v);
  return {offset_x_ + u * scale_, offset_y_ - v * scale_};
}

FigureStyle DefaultFigureStyle(const PanelCamera& camera, Rgb colour) {
  FigureStyle style;
  style.colour = colour;
  style.line_width = std::max(1.5, std::min(camera.width(), camera.height()) / 100.0);
  style.joint_radius = 1.1 * style.line_width;
  return style;
}

void DrawPanelBackground(cairo_t* cr, const PanelCamera& camera) {
  cairo_save(cr);
  cairo_rectangle(cr, 0, 0, camera.width(), camera.height());
  cairo_set_source_rgb(cr, kPanelBackground.r, kPanelBackground.g, kPanelBackground.b);
  cairo_fill(cr);
  if (HasGround(camera.view())) {
    const double y = std::floor(camera.ToPixel({0, 0, 0}).y) + 0.5;  // one crisp row
    cairo_set_source_rgb(cr, kGroundLine.r, kGroundLine.g, kGroundLine.b);
    cairo_set_line_width(cr, 1);
    cairo_move_to(cr, 0, y);
    cairo_line_to(cr, camera.width(), y);
    cairo_stroke(cr);
  }
  cairo_restore(cr);
}

void DrawStickFigure(cairo_t* cr, const PanelCamera& camera, const JointPositions& joints,
                     const FigureStyle& style) {
  std::array<PanelCamera::Pixel, kNumJoints> px;
  for (int j = 0; j < kNumJoints; ++j) px[j] = camera.ToPixel(joints[j]);
  cairo_save(cr);
  cairo_set_source_rgb(cr, style.colour.r, style.colour.g, style.colour.b);
  cairo_set_line_width(cr, style.line_width);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (int j = 0; j < kNumJoints; ++j) {
    const int parent = kJointParents[j];
    if (parent < 0) continue;
    cairo_move_to(cr, px[parent].x, px[parent].y);
    cairo_line_to(cr, px[j].x, px[j].y);
  }
  cairo_stroke(cr);
  for (int j = 0; j < kNumJoints; ++j) {
    cairo_new_sub_path(cr);
    cairo_arc(cr, px[j].x, px[j].y, style.joint_radius, 0, 2 * M_PI);
  }
  cairo_fill(cr);
  cairo_restore(cr);
}

}  // namespace motionedit::cli

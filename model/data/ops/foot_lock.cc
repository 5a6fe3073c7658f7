#include "model/data/ops/foot_lock.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace motionedit::data::ops {
namespace {

using motion::Mat3;
using motion::Vec3;

constexpr double kContactHeight = 0.05;  // metres above the floor
constexpr double kContactSpeed = 0.45;   // m/s
constexpr double kReach = 0.995;         // share of the leg's length IK may use

void RefreshFrame(PosedMotion& m, int f) {
  m.frames[f] = motion::ForwardKinematicsFrame(
      *m.skeleton, &m.motion.poses[static_cast<size_t>(f) * motion::kPoseDims], m.motion.Translation(f));
}

// Two-bone IK of one leg at one frame: the ankle to `target`, its world
// orientation kept.
void SolveLeg(PosedMotion& m, int f, int side, const Vec3& target) {
  const motion::FramePose& p = m.frames[f];
  const int h = Hip(side), k = Knee(side), a = Ankle(side);
  const Vec3 H = p.position[h], K = p.position[k], A = p.position[a];
  const Vec3 u = H - K, v = A - K;
  const double l1 = u.Norm(), l2 = v.Norm();
  const double d = std::clamp((target - H).Norm(), std::abs(l1 - l2) + 1e-4, l1 + l2 - 1e-4);
  const double current = AngleBetween(u, v);
  const double wanted = std::acos(std::clamp((l1 * l1 + l2 * l2 - d * d) / (2 * l1 * l2), -1.0, 1.0));
  Vec3 n = u.Cross(v);
  // A straight leg has no plane: bend about the knee's own flexion axis.
  if (n.Norm() < 1e-6) n = (p.rotation[k] * Vec3{1, 0, 0}) * -1.0;
  const Mat3 bend = AxisRotation(n, wanted - current);
  const Mat3 knee_world = bend * p.rotation[k];
  const Vec3 ankle = K + bend * v;
  const Mat3 swing = RotationBetween(ankle - H, target - H);
  const Mat3 hip_world = swing * p.rotation[h];
  const Mat3 ankle_world = p.rotation[a];
  SetWorldRotation(m.motion, f, h, p.rotation[kPelvis], hip_world);
  SetWorldRotation(m.motion, f, k, p.rotation[h], knee_world);  // local knee = R_h^T * bend * R_k
  SetWorldRotation(m.motion, f, a, swing * knee_world, ankle_world);
  RefreshFrame(m, f);
}

double LegLength(const PosedMotion& m, int side) {
  return m.skeleton->offset(Knee(side)).Norm() + m.skeleton->offset(Ankle(side)).Norm();
}

}  // namespace

double FloorHeight(const PosedMotion& m) {
  double lo = std::numeric_limits<double>::infinity();
  for (int f = 0; f < m.num_frames(); ++f)
    for (int s = 0; s < 2; ++s) lo = std::min(lo, m.P(f, Foot(s)).z);
  return lo;
}

FootContacts FindContacts(const PosedMotion& m) {
  const int n = m.num_frames();
  const double floor = FloorHeight(m);
  FootContacts c;
  for (int s = 0; s < 2; ++s) {
    c[s].assign(n, 0);
    for (int f = 0; f < n; ++f) {
      const Vec3 here = m.P(f, Foot(s));
      const Vec3 other = m.P(f > 0 ? f - 1 : std::min(1, n - 1), Foot(s));
      const double speed = n > 1 ? (here - other).Norm() * m.motion.fps : 0.0;
      c[s][f] = here.z < floor + kContactHeight && speed < kContactSpeed;
    }
    // Single frames are noise, not a stance.
    for (int f = 0; f < n; ++f)
      if (c[s][f] && (f == 0 || !c[s][f - 1]) && (f + 1 >= n || !c[s][f + 1])) c[s][f] = 0;
  }
  return c;
}

double ContactShare(const FootContacts& c) {
  if (c[0].empty()) return 0;
  int any = 0;
  for (size_t f = 0; f < c[0].size(); ++f) any += c[0][f] || c[1][f];
  return static_cast<double>(any) / c[0].size();
}

AnkleTargets PlantedAnkles(const PosedMotion& m, const FootContacts& contacts, const PosedMotion* heights) {
  const int n = m.num_frames();
  AnkleTargets t;
  for (int s = 0; s < 2; ++s) {
    t.active[s].assign(n, 0);
    t.position[s].assign(n, Vec3{});
    Vec3 anchor;
    for (int f = 0; f < n; ++f) {
      if (!contacts[s][f]) continue;
      if (f == 0 || !contacts[s][f - 1]) anchor = m.P(f, Ankle(s));
      const double z = heights && f < heights->num_frames() ? heights->P(f, Ankle(s)).z : m.P(f, Ankle(s)).z;
      t.active[s][f] = 1;
      t.position[s][f] = {anchor.x, anchor.y, z};
    }
  }
  return t;
}

double ReachAnkleTargets(PosedMotion& m, const AnkleTargets& targets, int blend) {
  const int n = m.num_frames();
  // Desired ankle positions in the world: the target inside a run, the free
  // position plus a fading share of the nearest run's correction around it.
  std::array<std::vector<Vec3>, 2> want;
  std::array<std::vector<uint8_t>, 2> use;
  for (int s = 0; s < 2; ++s) {
    want[s].assign(n, Vec3{});
    use[s].assign(n, 0);
    std::vector<Vec3> offset(n);
    for (int f = 0; f < n; ++f)
      if (targets.active[s][f]) offset[f] = targets.position[s][f] - m.P(f, Ankle(s));
    for (int f = 0; f < n; ++f) {
      if (targets.active[s][f]) {
        want[s][f] = targets.position[s][f];
        use[s][f] = 1;
        continue;
      }
      double best_w = 0;
      Vec3 best;
      for (int d = 1; d <= blend; ++d)
        for (int g : {f - d, f + d})
          if (g >= 0 && g < n && targets.active[s][g]) {
            const double w = 1.0 - static_cast<double>(d) / (blend + 1);
            if (w > best_w) best_w = w, best = offset[g];
          }
      if (best_w > 0) {
        want[s][f] = m.P(f, Ankle(s)) + best * best_w;
        use[s][f] = 1;
      }
    }
  }
  // Lower the pelvis where a leg cannot reach, smoothly.
  std::vector<double> drop(n, 0.0);
  for (int f = 0; f < n; ++f)
    for (int s = 0; s < 2; ++s) {
      if (!use[s][f]) continue;
      const Vec3 h = m.P(f, Hip(s)), d = want[s][f];
      const double reach = kReach * LegLength(m, s);
      const double horiz = std::hypot(d.x - h.x, d.y - h.y);
      const double vertical = horiz < reach ? std::sqrt(reach * reach - horiz * horiz) : 0.0;
      drop[f] = std::max(drop[f], std::min(0.2, (h.z - d.z) - vertical));
    }
  if (*std::max_element(drop.begin(), drop.end()) > 0) {
    constexpr int kSmooth = 4;
    std::vector<double> peak(n, 0.0), smooth(n, 0.0);
    for (int f = 0; f < n; ++f)
      for (int g = std::max(0, f - kSmooth); g <= std::min(n - 1, f + kSmooth); ++g) peak[f] = std::max(peak[f], drop[g]);
    for (int f = 0; f < n; ++f) {
      double sum = 0;
      int count = 0;
      for (int g = std::max(0, f - kSmooth); g <= std::min(n - 1, f + kSmooth); ++g) sum += peak[g], ++count;
      smooth[f] = sum / count;
    }
    for (int f = 0; f < n; ++f) {
      Vec3 t = m.motion.Translation(f);
      t.z -= smooth[f];
      m.motion.SetTranslation(f, t);
    }
    m.Refresh();
  }
  double worst = 0;
  for (int f = 0; f < n; ++f)
    for (int s = 0; s < 2; ++s) {
      if (!use[s][f]) continue;
      if ((want[s][f] - m.P(f, Ankle(s))).Norm() > 1e-4) SolveLeg(m, f, s, want[s][f]);
      if (targets.active[s][f]) worst = std::max(worst, (want[s][f] - m.P(f, Ankle(s))).Norm());
    }
  return worst;
}

double MaxPlantedSlide(const PosedMotion& m, const FootContacts& contacts) {
  double worst = 0;
  for (int s = 0; s < 2; ++s) {
    Vec3 anchor;
    for (int f = 0; f < m.num_frames() && f < static_cast<int>(contacts[s].size()); ++f) {
      if (!contacts[s][f]) continue;
      const Vec3 p = m.P(f, Foot(s));
      if (f == 0 || !contacts[s][f - 1]) anchor = p;
      worst = std::max(worst, std::hypot(p.x - anchor.x, p.y - anchor.y));
    }
  }
  return worst;
}

}  // namespace motionedit::data::ops

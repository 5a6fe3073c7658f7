#include "model/motion/floor_contact.h"

#include <algorithm>
#include <cmath>

#include "model/motion/kinematics.h"
#include "model/motion/skeleton.h"

namespace motionedit::motion {
namespace {

// SMPL left/right ankle and foot.
constexpr int kFootJoints[] = {7, 8, 10, 11};

}  // namespace

int FootContacts::num_planted() const { return static_cast<int>(std::count(planted.begin(), planted.end(), true)); }

absl::StatusOr<FootContacts> FindFootContacts(const Features& features, const FloorContactOptions& options) {
  auto m = DecodeFeatures(features);
  if (!m.ok()) return m.status();
  auto world = ForwardKinematics(Skeleton::Default(), *m);
  if (!world.ok()) return world.status();
  const int n = features.num_frames;
  const auto at = [&](int f, int j) { return &(*world)[(static_cast<size_t>(f) * kNumJoints + j) * 3]; };
  FootContacts c;
  c.height.resize(n);
  c.planted.assign(n, false);
  std::vector<int> lowest(n);
  for (int f = 0; f < n; ++f) {
    lowest[f] = kFootJoints[0];
    for (int j : kFootJoints)
      if (at(f, j)[2] < at(f, lowest[f])[2]) lowest[f] = j;
    c.height[f] = at(f, lowest[f])[2];
  }
  if (n < 2) return c;
  const int half = std::max(1, static_cast<int>(std::lround(0.5 * options.window_s * features.fps)));
  for (int f = 0; f < n; ++f) {
    const int a = std::max(0, f - 1), b = std::min(n - 1, f + 1);
    const double* p = at(a, lowest[f]);
    const double* q = at(b, lowest[f]);
    const double ground_speed = std::hypot(q[0] - p[0], q[1] - p[1]) * features.fps / (b - a);
    const double vertical_speed = std::abs(q[2] - p[2]) * features.fps / (b - a);
    double local_min = c.height[f];
    for (int g = std::max(0, f - half); g <= std::min(n - 1, f + half); ++g) local_min = std::min(local_min, c.height[g]);
    c.planted[f] = ground_speed <= options.max_speed && vertical_speed <= options.max_vertical_speed &&
                   c.height[f] - local_min <= options.margin;
  }
  return c;
}

absl::StatusOr<std::optional<double>> FloorHeight(const Features& features, const FloorContactOptions& options) {
  auto c = FindFootContacts(features, options);
  if (!c.ok()) return c.status();
  std::vector<double> h;
  for (size_t f = 0; f < c->height.size(); ++f)
    if (c->planted[f]) h.push_back(c->height[f]);
  if (h.empty()) return std::optional<double>();
  std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
  return std::optional<double>(h[h.size() / 2]);
}

absl::StatusOr<double> AnchorToFloor(Features* features, double floor, const FloorContactOptions& options) {
  auto c = FindFootContacts(*features, options);
  if (!c.ok()) return c.status();
  const int n = features->num_frames;
  if (c->num_planted() == 0) return 0.0;
  // The error on planted frames, averaged over the planted frames nearby.
  const int half = std::max(0, static_cast<int>(std::lround(0.5 * options.smooth_s * features->fps)));
  std::vector<double> shift(n, 0.0);
  std::vector<bool> known(n, false);
  for (int f = 0; f < n; ++f) {
    if (!c->planted[f]) continue;
    double sum = 0;
    int count = 0;
    for (int g = std::max(0, f - half); g <= std::min(n - 1, f + half); ++g)
      if (c->planted[g]) sum += c->height[g] - floor, ++count;
    shift[f] = sum / count;
    known[f] = true;
  }
  known[0] = true;  // unplanted, it keeps shift 0: frame 0's stored height has no drift
  // Bridge the frames in between linearly; hold the last known one to the end.
  int prev = 0;
  for (int f = 1; f <= n; ++f) {
    if (f < n && !known[f]) continue;
    for (int g = prev + 1; g < f; ++g)
      shift[g] = f == n ? shift[prev] : shift[prev] + (shift[f] - shift[prev]) * (g - prev) / double(f - prev);
    prev = f;
  }
  double largest = 0, before = 0;
  for (int f = 0; f < n; ++f) {
    features->Frame(f)[kTransDeltaOffset + 2] -= static_cast<float>(shift[f] - before);
    before = shift[f];
    largest = std::max(largest, std::abs(shift[f]));
  }
  return largest;
}

}  // namespace motionedit::motion

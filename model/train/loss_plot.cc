#include "model/train/loss_plot.h"

#ifdef MOTIONEDIT_NO_CAIRO  // MOTIONEDIT_MODEL_ONLY without Cairo (scripts/gpu_check)
namespace motionedit::train {
absl::Status PlotCurves(const std::string&, const std::vector<CurveSeries>&, const PlotOptions&) {
  return absl::UnimplementedError("this build has no Cairo (MOTIONEDIT_MODEL_ONLY): no loss plot");
}
}  // namespace motionedit::train
#else

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_format.h"

namespace motionedit::train {
namespace {

constexpr double kColors[][3] = {{0.12, 0.47, 0.71}, {0.84, 0.15, 0.16}, {0.17, 0.63, 0.17},
                                 {1.00, 0.50, 0.05}, {0.58, 0.40, 0.74}, {0.55, 0.34, 0.29}};

std::string Tick(double v) {
  if (v == 0) return "0";
  const double a = std::abs(v);
  if (a >= 1e4 || a < 1e-2) return absl::StrFormat("%.0e", v);
  if (a >= 100) return absl::StrFormat("%.0f", v);
  return absl::StrFormat("%.3g", v);
}

}  // namespace

absl::Status PlotCurves(const std::string& png_path, const std::vector<CurveSeries>& series,
                        const PlotOptions& o) {
  if (o.width < 200 || o.height < 150) return absl::InvalidArgumentError("plot size must be at least 200x150");
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  auto usable = [&](double x, double y) { return std::isfinite(x) && std::isfinite(y) && (!o.log_y || y > 0); };
  for (const auto& s : series)
    for (const auto& [x, y] : s.points)
      if (usable(x, y)) {
        const double v = o.log_y ? std::log10(y) : y;
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, v), y1 = std::max(y1, v);
      }
  if (!std::isfinite(x0)) return absl::InvalidArgumentError("nothing to plot: no finite (positive) values");
  if (x1 == x0) x1 = x0 + 1;
  if (y1 - y0 < 1e-9) y0 -= 0.5, y1 += 0.5;
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad, y1 += pad;

  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, o.width, o.height);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  const double left = 80, right = o.width - 170, top = 40, bottom = o.height - 50;
  auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * (right - left); };
  auto py = [&](double v) { return bottom - (v - y0) / (y1 - y0) * (bottom - top); };
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  // Grid and ticks.
  cairo_set_line_width(cr, 1);
  for (int i = 0; i <= 5; ++i) {
    const double v = y0 + (y1 - y0) * i / 5, y = py(v);
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, left, y), cairo_line_to(cr, right, y), cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_move_to(cr, 8, y + 4);
    cairo_show_text(cr, Tick(o.log_y ? std::pow(10, v) : v).c_str());
    const double xv = x0 + (x1 - x0) * i / 5, x = px(xv);
    cairo_move_to(cr, x - 12, bottom + 18);
    cairo_show_text(cr, Tick(xv).c_str());
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, left, top, right - left, bottom - top);
  cairo_stroke(cr);
  cairo_set_font_size(cr, 15);
  cairo_move_to(cr, left, 25);
  cairo_show_text(cr, o.title.c_str());
  cairo_set_font_size(cr, 12);
  cairo_move_to(cr, (left + right) / 2 - 15, o.height - 12);
  cairo_show_text(cr, "step");
  // Curves and legend.
  cairo_set_line_width(cr, 1.6);
  for (size_t k = 0; k < series.size(); ++k) {
    const auto* c = kColors[k % 6];
    cairo_set_source_rgb(cr, c[0], c[1], c[2]);
    bool started = false;
    for (const auto& [x, y] : series[k].points) {
      if (!usable(x, y)) continue;
      const double v = o.log_y ? std::log10(y) : y;
      if (!started) cairo_move_to(cr, px(x), py(v)), started = true;
      else cairo_line_to(cr, px(x), py(v));
    }
    cairo_stroke(cr);
    const double ly = top + 18 + 20 * k;
    cairo_move_to(cr, right + 15, ly), cairo_line_to(cr, right + 40, ly), cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_move_to(cr, right + 46, ly + 4);
    cairo_show_text(cr, series[k].name.c_str());
  }
  cairo_destroy(cr);
  const cairo_status_t st = cairo_surface_write_to_png(surface, png_path.c_str());
  cairo_surface_destroy(surface);
  if (st != CAIRO_STATUS_SUCCESS)
    return absl::InternalError(absl::StrFormat("cannot write '%s': %s", png_path, cairo_status_to_string(st)));
  return absl::OkStatus();
}

}  // namespace motionedit::train
#endif  // MOTIONEDIT_NO_CAIRO

// PNG plots of training curves (loss terms against steps), drawn with Cairo.
// Pure function; thread-safe (each call draws on its own surface).
#ifndef MOTIONEDIT_MODEL_TRAIN_LOSS_PLOT_H_
#define MOTIONEDIT_MODEL_TRAIN_LOSS_PLOT_H_

#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"

namespace motionedit::train {

struct CurveSeries {
  std::string name;                              // legend label, e.g. "diffusion"
  std::vector<std::pair<double, double>> points;  // (step, value)
};

struct PlotOptions {
  std::string title = "training loss";
  int width = 960;
  int height = 540;
  bool log_y = true;  // losses span decades; non-positive values are skipped
};

// Writes a PNG with one line per series, axes with ticks, and a legend.
// Errors: no finite points to draw, a non-positive size, or an unwritable path.
absl::Status PlotCurves(const std::string& png_path, const std::vector<CurveSeries>& series,
                        const PlotOptions& options = {});

}  // namespace motionedit::train

#endif  // MOTIONEDIT_MODEL_TRAIN_LOSS_PLOT_H_

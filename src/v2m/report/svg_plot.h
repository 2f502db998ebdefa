// The report's plots as inline SVG written here, so that report.html stays
// one offline file with no plotting library: a line plot of per-frame series
// (accuracy, error, time, PSNR per frame) and a horizontal bar chart (time
// and memory per stage). Each point and bar carries a <title>, which the
// browser shows as a tooltip, so exact values stay one hover away.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace v2m::report {

// How a plot writes its values: value × scale with `decimals` and `unit`
// ("%" with scale 100 for fractions, " s", " dB").
struct PlotUnit {
  double scale = 1;
  std::string unit;
  int decimals = 3;
};

struct PlotSeries {
  std::string label;
  std::vector<double> values;  // one per x position; NaN = no value there (a gap in the line)
  std::string colour;          // CSS colour
};

struct LinePlot {
  // Default member initializers throughout: the plots are written with
  // designated initializers naming only what they set.
  std::string id = {};                  // the <svg>'s id
  std::string title = {};               // above the plot
  std::vector<std::string> x = {};      // the x positions' labels (frame names)
  std::vector<PlotSeries> series = {};
  std::vector<bool> marked = {};        // positions drawn on a shaded band (held-out frames); may be empty
  std::string marked_label = {};        // the band's legend entry
  PlotUnit unit = {};
  std::optional<double> y_min = {}, y_max = {};  // the y axis reaches at least these; else rounded out from the data
  // A log10 y axis with ticks at the powers of ten, for figures spanning
  // decades (a median error of 0.05 % beside a 90th percentile of 20 %);
  // values ≤ 0 are left out. y_min and y_max are ignored.
  bool log_y = false;
};

// <figure class="plot">: title, then the SVG with axes, legend, one line per
// series and a dot per value. Empty when no series has a value to draw.
std::string LinePlotSvg(const LinePlot& plot);

struct BarChart {
  std::string id = {}, title = {};
  std::vector<std::string> labels = {};
  std::vector<double> values = {};  // ≥ 0; NaN = no bar
  std::string colour = {};
  PlotUnit unit = {};
};

// <figure class="plot">: one horizontal bar per label, its value written at its end.
std::string BarChartSvg(const BarChart& chart);

// Tick values at 1, 2 or 5 × 10^k from lo to hi, about `count` of them
// (exposed for the tests).
std::vector<double> NiceTicks(double lo, double hi, int count);

}  // namespace v2m::report

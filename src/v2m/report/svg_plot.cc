#include "v2m/report/svg_plot.h"

#include "v2m/report/report_html.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace v2m::report {

namespace {

// The SVG's own coordinates: the plots sit two to a row of the 1100 px page,
// so 540 units are about one CSS pixel each and the text keeps its size.
constexpr double kWidth = 540, kHeight = 220;
constexpr double kLeft = 56, kRight = 12, kTop = 30, kBottom = 34;

std::string Value(double v, const PlotUnit& u) { return fmt::format("{:.{}f}{}", v * u.scale, u.decimals, u.unit); }

// Decimals that tell ticks `step` apart once scaled.
int TickDecimals(double step, double scale) {
  const double scaled = std::abs(step * scale);
  return scaled > 0 ? std::clamp(static_cast<int>(std::ceil(-std::log10(scaled) - 1e-9)), 0, 6) : 0;
}

double NiceStep(double span, int count) {
  const double raw = span / std::max(count, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double n = raw / magnitude;
  return (n < 1.5 ? 1 : n < 3 ? 2 : n < 7 ? 5 : 10) * magnitude;
}

// The y axis: its ends in axis units (log10 of the value on a log axis).
struct Range {
  double lo, hi;
  bool log;
  bool Drawable(double v) const { return std::isfinite(v) && (!log || v > 0); }
  double Y(double v) const {
    const double a = log ? std::log10(v) : v;
    return kTop + (hi - a) / (hi - lo) * (kHeight - kTop - kBottom);
  }
};

// Decades from the smallest to the largest positive value, whole powers of ten.
Range LogRange(const LinePlot& plot) {
  double lo = INFINITY, hi = -INFINITY;
  for (const PlotSeries& s : plot.series)
    for (double v : s.values)
      if (std::isfinite(v) && v > 0) lo = std::min(lo, std::log10(v)), hi = std::max(hi, std::log10(v));
  lo = std::floor(lo + 1e-9), hi = std::ceil(hi - 1e-9);
  if (hi <= lo) hi = lo + 1;
  return {lo, hi, true};
}

// The y range: the data's, widened to the fixed ends, rounded out to ticks
// where not fixed, and never empty (a constant series gets a band around it).
Range YRange(const LinePlot& plot) {
  if (plot.log_y) return LogRange(plot);
  double lo = INFINITY, hi = -INFINITY;
  for (const PlotSeries& s : plot.series)
    for (double v : s.values)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (plot.y_min) lo = std::min(lo, *plot.y_min);
  if (plot.y_max) hi = std::max(hi, *plot.y_max);
  if (hi <= lo) {
    const double pad = lo != 0 ? std::abs(lo) * 0.1 : 1;
    if (!plot.y_min || lo > *plot.y_min) lo -= pad;
    if (!plot.y_max || hi < *plot.y_max) hi += pad;
  }
  const double step = NiceStep(hi - lo, 5);
  if (!plot.y_min || lo < *plot.y_min) lo = std::floor(lo / step + 1e-9) * step;
  if (!plot.y_max || hi > *plot.y_max) hi = std::ceil(hi / step - 1e-9) * step;
  return {lo, hi, false};
}

std::string Legend(const LinePlot& plot) {
  std::string out;
  double x = kLeft;
  const auto entry = [&](const std::string& label, const std::string& swatch) {
    out += fmt::format("<rect x=\"{:.1f}\" y=\"6\" width=\"12\" height=\"10\" fill=\"{}\"/>"
                       "<text x=\"{:.1f}\" y=\"15\" class=\"legend\">{}</text>",
                       x, swatch, x + 16, EscapeHtml(label));
    x += 16 + 6.2 * static_cast<double>(label.size()) + 14;
  };
  for (const PlotSeries& s : plot.series) entry(s.label, s.colour);
  if (std::find(plot.marked.begin(), plot.marked.end(), true) != plot.marked.end()) entry(plot.marked_label, "#f1dfb8");
  return out;
}

std::string YAxis(const Range& range, const PlotUnit& unit) {
  std::string out;
  std::vector<double> ticks;
  if (range.log)
    for (double k = range.lo; k <= range.hi; ++k) ticks.push_back(std::pow(10.0, k));
  else
    ticks = NiceTicks(range.lo, range.hi, 5);
  const int linear = ticks.size() > 1 ? TickDecimals(ticks[1] - ticks[0], unit.scale) : unit.decimals;
  for (double t : ticks) {
    const double y = range.Y(t);
    const int decimals = range.log ? TickDecimals(t, unit.scale) : linear;
    out += fmt::format("<line x1=\"{:.1f}\" x2=\"{:.1f}\" y1=\"{:.1f}\" y2=\"{:.1f}\" class=\"grid\"/>"
                       "<text x=\"{:.1f}\" y=\"{:.1f}\" class=\"tick\" text-anchor=\"end\">{:.{}f}{}</text>",
                       kLeft, kWidth - kRight, y, y, kLeft - 5, y + 3.5, t * unit.scale, decimals,
                       EscapeHtml(unit.unit));
  }
  return out;
}

// Frame names under the x axis, every k-th so that they do not overlap.
std::string XAxis(const LinePlot& plot, double step) {
  std::size_t longest = 1;
  for (const std::string& x : plot.x) longest = std::max(longest, x.size());
  const double fit = (kWidth - kLeft - kRight) / (6.0 * static_cast<double>(longest) + 10);
  const std::size_t n = plot.x.size();
  const std::size_t stride = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(static_cast<double>(n) / fit)));
  std::string out;
  for (std::size_t i = 0; i < n; i += stride)
    out += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" class=\"tick\" text-anchor=\"middle\">{}</text>",
                       kLeft + (static_cast<double>(i) + 0.5) * step, kHeight - kBottom + 14, EscapeHtml(plot.x[i]));
  return out;
}

std::string Line(const LinePlot& plot, const PlotSeries& s, const Range& range, double step) {
  std::string path, dots;
  bool pen_down = false;
  for (std::size_t i = 0; i < s.values.size() && i < plot.x.size(); ++i) {
    const double v = s.values[i];
    if (!range.Drawable(v)) {
      pen_down = false;  // a gap, not a line across the missing frame
      continue;
    }
    const double x = kLeft + (static_cast<double>(i) + 0.5) * step, y = range.Y(v);
    path += fmt::format("{}{:.1f},{:.1f} ", pen_down ? "L" : "M", x, y);
    pen_down = true;
    dots += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"2.4\"><title>{}: {} {}</title></circle>", x, y,
                        EscapeHtml(plot.x[i]), EscapeHtml(s.label), EscapeHtml(Value(v, plot.unit)));
  }
  return fmt::format("<path d=\"{}\" stroke=\"{}\" class=\"line\"/><g fill=\"{}\">{}</g>", path, s.colour, s.colour,
                     dots);
}

bool HasDrawableValue(const PlotSeries& s, bool log_y) {
  for (double v : s.values)
    if (std::isfinite(v) && (!log_y || v > 0)) return true;
  return false;
}

std::string Figure(const std::string& id, const std::string& title, double height, const std::string& body) {
  return fmt::format("<figure class=\"plot\"><figcaption>{}</figcaption>\n<svg id=\"{}\" viewBox=\"0 0 {} {:.0f}\" "
                     "role=\"img\" aria-label=\"{}\">{}</svg></figure>\n",
                     EscapeHtml(title), EscapeHtml(id), kWidth, height, EscapeHtml(title), body);
}

}  // namespace

std::vector<double> NiceTicks(double lo, double hi, int count) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return {lo};
  const double step = NiceStep(hi - lo, count);
  std::vector<double> ticks;
  // + 0.0: the tick at zero is +0, not the −0 that ceil(−ε) gives (written "-0").
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; ++k) ticks.push_back(k * step + 0.0);
  return ticks;
}

std::string LinePlotSvg(const LinePlot& given) {
  // Series without a value to draw (no weak-texture masks in the dataset, a
  // figure a stage does not write) are left out of the legend too.
  LinePlot plot = given;
  std::erase_if(plot.series, [&](const PlotSeries& s) { return !HasDrawableValue(s, plot.log_y); });
  if (plot.x.empty() || plot.series.empty()) return "";
  const Range range = YRange(plot);
  const double step = (kWidth - kLeft - kRight) / static_cast<double>(plot.x.size());
  std::string body;
  for (std::size_t i = 0; i < plot.marked.size() && i < plot.x.size(); ++i)
    if (plot.marked[i])
      body += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" class=\"band\"/>",
                          kLeft + static_cast<double>(i) * step, kTop, step, kHeight - kTop - kBottom);
  body += YAxis(range, plot.unit) + XAxis(plot, step);
  body += fmt::format("<line x1=\"{0}\" x2=\"{0}\" y1=\"{1}\" y2=\"{2}\" class=\"axis\"/>", kLeft, kTop,
                      kHeight - kBottom);
  for (const PlotSeries& s : plot.series) body += Line(plot, s, range, step);
  return Figure(plot.id, plot.title, kHeight, Legend(plot) + body);
}

std::string BarChartSvg(const BarChart& chart) {
  constexpr double kRow = 22, kLabels = 96, kValueRoom = 80;
  double max = 0;
  for (double v : chart.values)
    if (std::isfinite(v)) max = std::max(max, v);
  std::string body;
  for (std::size_t i = 0; i < chart.labels.size() && i < chart.values.size(); ++i) {
    const double y = 4 + static_cast<double>(i) * kRow, v = chart.values[i];
    body += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" class=\"tick\" text-anchor=\"end\">{}</text>", kLabels - 6,
                        y + 14, EscapeHtml(chart.labels[i]));
    if (!std::isfinite(v)) continue;
    const double length = max > 0 ? std::max(1.0, v / max * (kWidth - kLabels - kValueRoom)) : 1.0;
    const std::string value = Value(v, chart.unit);
    body += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"15\" fill=\"{}\"><title>{}: {}</title></rect>"
                        "<text x=\"{:.1f}\" y=\"{:.1f}\" class=\"tick\">{}</text>",
                        kLabels, y + 3, length, chart.colour, EscapeHtml(chart.labels[i]), EscapeHtml(value),
                        kLabels + length + 5, y + 14, EscapeHtml(value));
  }
  return Figure(chart.id, chart.title, 8 + kRow * static_cast<double>(chart.labels.size()), body);
}

}  // namespace v2m::report

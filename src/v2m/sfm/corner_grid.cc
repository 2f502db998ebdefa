#include "v2m/sfm/corner_grid.h"

#include "v2m/core/error.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

namespace v2m::sfm {
namespace {

void Require(bool ok, const char* field, const std::string& value, const char* expected) {
  if (!ok) throw InvalidArgument(std::string("CornerGridOptions.") + field + " = " + value + ": expected " + expected);
}

// Points in square buckets of the minimum distance: a distance query looks
// at the 3 × 3 buckets around a position only.
class PointBuckets {
 public:
  PointBuckets(int width, int height, double min_distance)
      : cell_(std::max(1.0, min_distance)),
        cols_(static_cast<int>(std::ceil(width / cell_)) + 1),
        rows_(static_cast<int>(std::ceil(height / cell_)) + 1),
        min_sq_(min_distance * min_distance),
        buckets_(static_cast<std::size_t>(cols_) * rows_) {}

  void Add(const cv::Point2f& p) { buckets_[Index(BucketX(p), BucketY(p))].push_back(p); }

  bool FarFromAll(const cv::Point2f& p) const {
    const int bx = BucketX(p), by = BucketY(p);
    for (int y = std::max(0, by - 1); y <= std::min(rows_ - 1, by + 1); ++y)
      for (int x = std::max(0, bx - 1); x <= std::min(cols_ - 1, bx + 1); ++x)
        for (const cv::Point2f& q : buckets_[Index(x, y)]) {
          const double dx = p.x - q.x, dy = p.y - q.y;
          if (dx * dx + dy * dy < min_sq_) return false;
        }
    return true;
  }

 private:
  int BucketX(const cv::Point2f& p) const { return std::clamp(static_cast<int>(p.x / cell_), 0, cols_ - 1); }
  int BucketY(const cv::Point2f& p) const { return std::clamp(static_cast<int>(p.y / cell_), 0, rows_ - 1); }
  std::size_t Index(int x, int y) const { return static_cast<std::size_t>(y) * cols_ + x; }

  double cell_;
  int cols_, rows_;
  double min_sq_;
  std::vector<std::vector<cv::Point2f>> buckets_;
};

struct Candidate {
  float response;
  int y, x;
};

// Pixel range [begin, end) of cell `i` of `n` over `size` pixels.
std::pair<int, int> CellRange(int i, int n, int size) {
  return {static_cast<int>(static_cast<long long>(i) * size / n),
          static_cast<int>(static_cast<long long>(i + 1) * size / n)};
}

// The median of the response over the image: the level of its flat parts
// when they cover half of it (on an image textured all over it is higher).
double MedianResponse(const cv::Mat& eig) {
  std::vector<float> v;
  v.reserve(eig.total());
  for (int y = 0; y < eig.rows; ++y) v.insert(v.end(), eig.ptr<float>(y), eig.ptr<float>(y) + eig.cols);
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

int CornerGridOptions::ShareOfCell() const { return std::max(1, max_corners / (grid_columns * grid_rows)); }

void CornerGridOptions::Check() const {
  Require(grid_columns >= 1, "grid_columns", std::to_string(grid_columns), ">= 1");
  Require(grid_rows >= 1, "grid_rows", std::to_string(grid_rows), ">= 1");
  Require(max_corners >= 1, "max_corners", std::to_string(max_corners), ">= 1");
  Require(quality_level > 0 && quality_level < 1, "quality_level", std::to_string(quality_level), "in (0, 1)");
  Require(min_quality_level > 0 && min_quality_level <= quality_level, "min_quality_level",
          std::to_string(min_quality_level), "in (0, quality_level]");
  Require(std::isfinite(noise_multiple) && noise_multiple >= 0, "noise_multiple", std::to_string(noise_multiple), ">= 0");
  Require(std::isfinite(min_distance_px) && min_distance_px >= 0, "min_distance_px", std::to_string(min_distance_px),
          ">= 0");
  Require(block_size >= 2, "block_size", std::to_string(block_size), ">= 2");
  Require(border_px >= 0, "border_px", std::to_string(border_px), ">= 0");
}

namespace {

// The cell of the nearest pixel, the same as CellRange's pixel ranges: the
// largest i with floor(i·size/n) <= x, i.e. ceil((x + 1)·n/size) − 1.
int CellIndex(float coordinate, int n, int size) {
  const long long x = std::clamp(static_cast<long long>(std::lround(coordinate)), 0LL, size - 1LL);
  return static_cast<int>(((x + 1) * n - 1) / size);
}

}  // namespace

int GridCellOf(const cv::Point2f& p, int width, int height, const CornerGridOptions& o) {
  return CellIndex(p.y, o.grid_rows, height) * o.grid_columns + CellIndex(p.x, o.grid_columns, width);
}

std::vector<cv::Point2f> DetectGridCorners(const cv::Mat& grey, const std::vector<cv::Point2f>& live,
                                           const CornerGridOptions& o) {
  if (grey.empty() || grey.type() != CV_8UC1) throw InvalidArgument("DetectGridCorners: expected a non-empty CV_8UC1 image");
  const int w = grey.cols, h = grey.rows;
  const int share = o.ShareOfCell();
  std::vector<int> count(static_cast<std::size_t>(o.grid_columns) * o.grid_rows, 0);
  PointBuckets taken(w, h, o.min_distance_px);
  for (const cv::Point2f& p : live) {
    ++count[GridCellOf(p, w, h, o)];
    taken.Add(p);
  }
  if (std::none_of(count.begin(), count.end(), [&](int c) { return c < share; })) return {};

  cv::Mat eig, peaks;
  cv::cornerMinEigenVal(grey, eig, o.block_size, 3);
  cv::dilate(eig, peaks, cv::Mat());
  const int b = o.border_px;
  if (w <= 2 * b || h <= 2 * b) return {};
  double strongest = 0;
  cv::minMaxLoc(eig(cv::Rect(b, b, w - 2 * b, h - 2 * b)), nullptr, &strongest);
  if (strongest <= 0) return {};
  double level = o.quality_level * strongest;
  if (o.noise_multiple > 0)
    level = std::min(level, std::max(o.min_quality_level * strongest, o.noise_multiple * MedianResponse(eig)));
  const float threshold = static_cast<float>(level);

  std::vector<cv::Point2f> corners;
  std::vector<Candidate> candidates;
  for (int row = 0; row < o.grid_rows; ++row) {
    const auto [y0, y1] = CellRange(row, o.grid_rows, h);
    for (int col = 0; col < o.grid_columns; ++col) {
      const int cell = row * o.grid_columns + col;
      if (count[cell] >= share) continue;
      const auto [x0, x1] = CellRange(col, o.grid_columns, w);
      candidates.clear();
      for (int y = std::max(y0, b); y < std::min(y1, h - b); ++y) {
        const float* e = eig.ptr<float>(y);
        const float* m = peaks.ptr<float>(y);
        for (int x = std::max(x0, b); x < std::min(x1, w - b); ++x)
          if (e[x] >= threshold && e[x] == m[x]) candidates.push_back({e[x], y, x});
      }
      std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& c) {
        return std::tie(c.response, a.y, a.x) < std::tie(a.response, c.y, c.x);
      });
      int need = share - count[cell];
      for (const Candidate& c : candidates) {
        if (need == 0) break;
        const cv::Point2f p(static_cast<float>(c.x), static_cast<float>(c.y));
        if (!taken.FarFromAll(p)) continue;
        taken.Add(p);
        corners.push_back(p);
        --need;
      }
    }
  }
  return corners;
}

}  // namespace v2m::sfm

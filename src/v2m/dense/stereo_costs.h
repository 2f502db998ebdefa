// Data costs of a rectified image pair (dissertation Sec. 2.2, spec §2.2),
// left image as reference: label j is the disparity j and the left pixel
// (x, y) corresponds to the right pixel (x − j, y).
//
// Per pixel and label a matching term m(x, y, j) is summed over a square
// window by running box filters (a column sum per pixel and label updated by
// one entering and one leaving row, then a running sum along the row), so the
// cost of a label does not grow with the window:
//
//   census  m = Hamming(census_L(x, y), census_R(x − j, y)); the census
//           transform compares every pixel of a census_width × census_height
//           window with the centre (bit = I(neighbour) < I(centre), the spec's
//           reading [R] of Sec. 2.2.3); window = 1 uses the Hamming distance
//           alone, larger windows sum it (Hamming over windows).
//   sad     m = min(|L(x, y) − R(x − j, y)|, ε_max), truncated SAD (2.4).
//   ncc     zero-mean NCC over the window, cost (1 − ncc)/2 (2.6); windows
//           of zero variance cost 1.
//
// Every cost is then mapped to the integer range [0, max_cost] (max_cost ≤
// kMaxCost = 2047): c = ⌊raw · M / 65536⌋ with M = ⌊max_cost · 65536 /
// raw_max⌋ (raw_max = the largest possible window sum), i.e. the normalised
// cost of Sec. 2.2.1 × max_cost, as SGM's 16-bit arithmetic needs
// (Sec. 4.5.3: "εmax and λ2 ≤ 2048").
//
// Borders: pixel coordinates outside the image are clamped (replicated
// border), for the windows and for x − j < 0. Labels j > x (the match would
// lie left of the right image: "out of frame") get a neutral cost halfway
// between the pixel's best and mean in-frame cost,
//   ⌊(min_{j' ≤ x} c(x, y, j') + ⌊mean_{j' ≤ x} c(x, y, j')⌋) / 2⌋,
// so that the smoothness term can carry the neighbours' disparity into the
// left border strip where no in-frame label matches, without the
// out-of-frame labels tying with the best match everywhere in the strip.
// (The best in-frame cost itself, the first choice, made SGM pick
// out-of-frame labels for 88 % of Cones' strip; docs/dense.md.)
#pragma once

#include "v2m/dense/cost_volume.h"

#include <opencv2/core.hpp>

#include <memory>
#include <string>

namespace v2m::dense {

enum class CostType { kCensus, kSad, kNcc };

// "census", "sad", "ncc"; throws InvalidArgument otherwise.
CostType ParseCostType(const std::string& name);
const char* CostTypeName(CostType type);

struct StereoCostOptions {
  CostType type = CostType::kCensus;
  // Census transform window, odd sides, width·height − 1 ≤ 64 bits (5×5, 7×7,
  // 9×7). 0 × 0 = the matcher's choice (StereoCensusWindow in stereo.h): 7×5
  // for SGM, 9×7 otherwise; a cost source made directly uses 9×7.
  int census_width = 0;
  int census_height = 0;
  // Side of the square aggregation window (odd, ≥ 1); 0 = the default of the
  // type: census 3, sad 5, ncc 5.
  int window = 0;
  // ε_max of truncated SAD, grey levels (1 … 255).
  int truncation = 40;
  // The integer the largest cost maps to (≤ kMaxCost). Lower it when λ2
  // must exceed the cost range (the automatic penalties do).
  int max_cost = kMaxCost;

  int EffectiveWindow() const;
  // A copy with the census window filled in (9×7 when left 0 × 0).
  StereoCostOptions Resolved() const;
  // Largest window sum of the matching term (the 2047 of the scaled cost).
  int RawMax() const;
  // Throws InvalidArgument naming the field.
  void Check() const;
};

// The costs of a rectified pair as a row source (rows are computed when
// read; each reader keeps window + 1 rows of state). left, right: CV_8UC1 of
// the same size; 1 ≤ labels ≤ width. The images are copied.
// Throws InvalidArgument on bad images, labels or options.
std::unique_ptr<CostSource> MakeRectifiedCostSource(const cv::Mat& left, const cv::Mat& right, int labels,
                                                    const StereoCostOptions& options);

// Bytes a reader of such a source allocates (for the memory formula).
std::size_t RectifiedReaderBytes(int width, int labels, const StereoCostOptions& options);

// The census transform of one image as nibble planes: plane p, pixel x of
// row y at planes[p·width + x] = bits 4p … 4p+3 of the descriptor (bit k set
// iff the k-th window pixel, in raster order without the centre, is darker
// than the centre). Exposed for the tests.
void CensusRowPlanes(const cv::Mat& image, int y, int census_width, int census_height, std::uint8_t* planes);
int CensusBits(int census_width, int census_height);

}  // namespace v2m::dense

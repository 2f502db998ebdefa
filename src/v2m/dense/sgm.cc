#include "v2m/dense/sgm.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/dense/kernels.h"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

namespace v2m::dense {

void SgmOptions::Check() const {
  if (paths != 8 && paths != 16) throw InvalidArgument("SGM paths " + std::to_string(paths) + ": expected 8 or 16");
  if (p1 < 1 || p1 > kMaxPenalty)
    throw InvalidArgument("SGM λ1 (p1) " + std::to_string(p1) + ": expected 1 … " + std::to_string(kMaxPenalty));
  if (p2 < p1 || p2 > kMaxPenalty)
    throw InvalidArgument("SGM λ2 (p2) " + std::to_string(p2) + ": expected λ1 = " + std::to_string(p1) + " … " +
                          std::to_string(kMaxPenalty));
  if (p2_gradient < 0 || p2_gradient > 255)
    throw InvalidArgument("SGM adaptive-λ2 gradient " + std::to_string(p2_gradient) + ": expected 0 … 255");
}

namespace {

struct Direction {
  int rx, ry;
};
// Local coordinates of a sweep (i along the row in sweep order, rows in
// sweep order): the directions whose predecessor is above or to the left.
constexpr Direction kForward8[4] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}};
constexpr Direction kForward16[8] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {2, 1}, {-2, 1}, {1, 2}, {-1, 2}};

std::size_t SlotStride(int stride) { return static_cast<std::size_t>(stride) + 16; }
std::size_t SlotArrayElems(int width, int stride) { return 16 + static_cast<std::size_t>(width) * SlotStride(stride); }
// A path along the row (ry = 0) only ever reads the previous pixel: two slots
// used in turn instead of a row of them (less memory and no dirty row of
// path costs evicted from the caches per row).
std::size_t PathArrayElems(const Direction& d, int width, int stride) {
  return d.ry == 0 ? SlotArrayElems(std::min(width, 2), stride) : SlotArrayElems(width, stride);
}

std::size_t SweepBytes(int width, int labels, const SgmOptions& o) {
  const int S = PaddedLabels(labels);
  const Direction* dirs = o.paths == 16 ? kForward16 : kForward8;
  std::size_t bytes = 0;
  for (int p = 0; p < o.paths / 2; ++p)
    bytes += static_cast<std::size_t>(dirs[p].ry + 1) * PathArrayElems(dirs[p], width, S) * 2;
  bytes += static_cast<std::size_t>(width) * S * 2;  // final row
  bytes += (static_cast<std::size_t>(S) + 48) * 2;   // zero slot
  if (o.p2_gradient > 0) bytes += static_cast<std::size_t>(o.paths / 2) * width * 2;
  return bytes;
}

enum RowState : int { kFree = 0, kBusy = 1, kDone = 2, kAborted = 3 };

// Buffers of one sweep.
struct SweepBuffers {
  std::vector<AlignedArray<std::uint16_t>> arrays;
  AlignedArray<std::uint16_t> zero, out;
  std::vector<std::vector<std::uint16_t>> p2;
  std::size_t Bytes() const {
    std::size_t b = (zero.size() + out.size()) * 2;
    for (const auto& a : arrays) b += a.size() * 2;
    for (const auto& v : p2) b += v.size() * 2;
    return b;
  }
};

}  // namespace

struct SgmWorkspace::Buffers {
  CostVolume volume;
  SweepBuffers sweeps[2];
};

class SgmAccess {
 public:
  static SgmWorkspace::Buffers& Get(SgmWorkspace& w) { return *w.buffers_; }
};

SgmWorkspace::SgmWorkspace() : buffers_(new Buffers) {}
SgmWorkspace::~SgmWorkspace() { delete buffers_; }
std::size_t SgmWorkspace::bytes() const {
  return buffers_->volume.bytes() + buffers_->sweeps[0].Bytes() + buffers_->sweeps[1].Bytes();
}
void SgmWorkspace::Release() {
  delete buffers_;
  buffers_ = new Buffers;
}

namespace {

class Sweeper {
 public:
  Sweeper(const CostSource& costs, const SgmOptions& o, const cv::Mat& guide, const SgmRowSink& sink,
          CostVolume& volume, bool write_back, SweepBuffers* buffers)
      : costs_(costs), o_(o), guide_(guide), sink_(sink), volume_(volume), write_back_(write_back), buffers_(buffers),
        states_(static_cast<std::size_t>(costs.height())) {
    for (auto& s : states_) s.store(kFree, std::memory_order_relaxed);
  }

  void Run() {
    // Two tasks; with one thread they simply run one after the other.
    ParallelFor(
        0, 2,
        [&](std::int64_t b, std::int64_t e) {
          for (std::int64_t t = b; t < e; ++t) Guarded(t == 0);
        },
        1);
  }

 private:
  void Guarded(bool top_down) {
    try {
      Sweep(top_down, buffers_[top_down ? 0 : 1]);
    } catch (...) {
      aborted_.store(true);
      for (auto& s : states_) {
        s.store(kAborted);
        s.notify_all();
      }
      throw;
    }
  }

  void Sweep(bool top_down, SweepBuffers& b);

  const CostSource& costs_;
  const SgmOptions& o_;
  const cv::Mat& guide_;
  const SgmRowSink& sink_;
  CostVolume& volume_;
  bool write_back_;
  SweepBuffers* buffers_;  // [2]
  std::vector<std::atomic<int>> states_;
  std::atomic<bool> aborted_{false};
};

void Sweeper::Sweep(bool top_down, SweepBuffers& b) {
  const int W = costs_.width(), H = costs_.height(), D = costs_.labels(), S = costs_.stride();
  const internal::Kernels& k = internal::ActiveKernels();
  const int np = o_.paths / 2;
  const Direction* dirs = o_.paths == 16 ? kForward16 : kForward8;
  const std::size_t SS = SlotStride(S);

  // Path buffers: ry + 1 slot arrays per path, guards 0xFFFF (kept when the
  // workspace already holds arrays of this size: only the guards are read
  // before being written).
  std::vector<std::size_t> elems;
  for (int p = 0; p < np; ++p)
    for (int k = 0; k <= dirs[p].ry; ++k) elems.push_back(PathArrayElems(dirs[p], W, S));
  bool same = b.arrays.size() == elems.size();
  for (std::size_t a = 0; same && a < elems.size(); ++a) same = b.arrays[a].size() == elems[a];
  if (!same) {
    b.arrays.clear();
    for (std::size_t e : elems) b.arrays.emplace_back(e);
  }
  for (auto& a : b.arrays) a.Fill(0xFFFF);
  std::vector<int> first_array(np);
  for (int p = 0, n = 0; p < np; n += dirs[p].ry + 1, ++p) first_array[p] = n;
  auto& arrays = b.arrays;
  if (b.zero.size() != static_cast<std::size_t>(S) + 48) b.zero.Reset(static_cast<std::size_t>(S) + 48);
  b.zero.Fill(0);
  if (b.out.size() != static_cast<std::size_t>(W) * S) b.out.Reset(static_cast<std::size_t>(W) * S);
  auto& out = b.out;
  auto& zero = b.zero;
  b.p2.resize(o_.p2_gradient > 0 ? np : 0);
  for (auto& v : b.p2) v.resize(W);
  auto& p2 = b.p2;

  internal::SgmRowArgs args;
  args.width = W, args.labels = D, args.stride = S, args.slot_stride = static_cast<int>(SS);
  args.npaths = np;
  args.p1 = static_cast<std::uint16_t>(o_.p1), args.p2 = static_cast<std::uint16_t>(o_.p2);
  args.reversed = !top_down;
  args.zero_slot = zero.data() + 16;

  std::uint16_t p2_table[256];
  for (int step = 0; step < 256; ++step) {
    const int g = std::max(1, o_.p2_gradient);
    p2_table[step] = static_cast<std::uint16_t>(std::max(o_.p1, o_.p2 * g / std::max(g, step)));
  }

  auto reader = costs_.Rows(0, H, top_down);
  for (int r = 0; r < H; ++r) {
    const int y = top_down ? r : H - 1 - r;
    args.cost = reader->Next();
    int expected = kFree;
    const bool first = states_[y].compare_exchange_strong(expected, kBusy, std::memory_order_acq_rel);
    if (!first) {
      int s;
      while ((s = states_[y].load(std::memory_order_acquire)) != kDone) {
        if (s == kAborted || aborted_.load()) return;
        states_[y].wait(s, std::memory_order_acquire);
      }
    }
    for (int p = 0; p < np; ++p) {
      const int ry = dirs[p].ry, n = ry + 1;
      internal::SgmPath& path = args.paths[p];
      path.rx = dirs[p].rx, path.ry = ry;
      path.ring = ry == 0;
      path.cur = arrays[first_array[p] + r % n].data() + 16;
      path.prev = r >= ry ? arrays[first_array[p] + (r - ry) % n].data() + 16 : nullptr;
      path.p2 = nullptr;
      if (o_.p2_gradient > 0 && r >= ry) {
        // λ2' by the intensity step to the predecessor, through the table of
        // the 256 possible steps (no division per pixel).
        const int rx = dirs[p].rx;
        const int yp = top_down ? y - ry : y + ry;
        const std::uint8_t* row = guide_.ptr<std::uint8_t>(y);
        const std::uint8_t* prow = guide_.ptr<std::uint8_t>(yp);
        std::uint16_t* q = p2[p].data();
        // In image x: the predecessor is x − rx (top-down) or x + rx, and the
        // local index i = x or W − 1 − x.
        const int dx = top_down ? -rx : rx;
        const int x0 = std::clamp(-dx, 0, W), x1 = std::clamp(W - dx, x0, W);
        for (int x = 0; x < x0; ++x) q[top_down ? x : W - 1 - x] = static_cast<std::uint16_t>(o_.p2);
        for (int x = x1; x < W; ++x) q[top_down ? x : W - 1 - x] = static_cast<std::uint16_t>(o_.p2);
        const std::uint8_t* pr = prow + dx;
        if (top_down) {
          for (int x = x0; x < x1; ++x) q[x] = p2_table[row[x] > pr[x] ? row[x] - pr[x] : pr[x] - row[x]];
        } else {
          std::uint16_t* qr = q + (W - 1);
          for (int x = x0; x < x1; ++x) qr[-x] = p2_table[row[x] > pr[x] ? row[x] - pr[x] : pr[x] - row[x]];
        }
        path.p2 = q;
      }
    }
    args.sum = volume_.row(y);
    args.first = first;
    args.out = first ? nullptr : out.data();
    args.write_back = write_back_;
    k.sgm_row(args);
    if (first) {
      states_[y].store(kDone, std::memory_order_release);
      states_[y].notify_all();
    } else {
      sink_(y, out.data(), args.cost);
    }
  }
}

}  // namespace

std::size_t SgmBytes(int width, int height, int labels, const SgmOptions& options) {
  return static_cast<std::size_t>(width) * height * PaddedLabels(labels) * 2 + 2 * SweepBytes(width, labels, options) +
         static_cast<std::size_t>(height) * sizeof(std::atomic<int>);
}

void AggregateSgm(const CostSource& costs, const SgmOptions& options, const cv::Mat& guide, const SgmRowSink& sink,
                  CostVolume* aggregated, SgmWorkspace* workspace) {
  options.Check();
  if (options.p2_gradient > 0 &&
      (guide.type() != CV_8UC1 || guide.cols != costs.width() || guide.rows != costs.height()))
    throw InvalidArgument("SGM adaptive λ2: needs an 8-bit grey guide image of the cost size");
  if (static_cast<long>(costs.stride()) + 16 > 32767)
    throw InvalidArgument("SGM: too many labels (" + std::to_string(costs.labels()) + ")");
  SgmWorkspace local;
  SgmWorkspace::Buffers& w = SgmAccess::Get(workspace && !aggregated ? *workspace : local);
  if (w.volume.width() != costs.width() || w.volume.height() != costs.height() ||
      w.volume.stride() != costs.stride() || w.volume.labels() != costs.labels()) {
    w.volume = CostVolume();  // free first: never two volumes at once
    w.volume = CostVolume(costs.width(), costs.height(), costs.labels());
  }
  Sweeper sweeper(costs, options, guide, sink, w.volume, aggregated != nullptr, w.sweeps);
  sweeper.Run();
  if (aggregated) *aggregated = std::move(w.volume);
}

CostVolume AggregateSgm(const CostSource& costs, const SgmOptions& options, const cv::Mat& guide) {
  CostVolume volume;
  AggregateSgm(costs, options, guide, [](int, const std::uint16_t*, const std::uint16_t*) {}, &volume);
  return volume;
}

}  // namespace v2m::dense

#include "v2m/tessellate/tsdf_volume.h"

#include "v2m/core/error.h"
#include "v2m/core/parallel.h"
#include "v2m/tessellate/marching_cubes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace v2m::tessellate {

namespace {

constexpr int kBlock = 8;  // voxels per block side
constexpr int kWeightUnit = 64;  // stored weights are multiples of 1/64 observation
constexpr int kBlockVoxels = kBlock * kBlock * kBlock;
constexpr std::int64_t kKeyOffset = std::int64_t{1} << 20;  // 21 bits per block coordinate in the key
// Block coordinates are kept within ±2^16 so that voxel coordinates fit the
// 20 bits per axis of an edge key (±2^19); points beyond are not fused.
constexpr std::int64_t kMaxBlock = std::int64_t{1} << 16;

std::uint64_t BlockKey(std::int64_t bx, std::int64_t by, std::int64_t bz) {
  return (static_cast<std::uint64_t>(bx + kKeyOffset) << 42) | (static_cast<std::uint64_t>(by + kKeyOffset) << 21) |
         static_cast<std::uint64_t>(bz + kKeyOffset);
}

int VoxelIndex(int x, int y, int z) { return (z * kBlock + y) * kBlock + x; }

// Nearest pixel of (u, v), or false outside the image. (u, v) > −0.5, so
// truncating u + 0.5 rounds it (as lround would, without its call).
inline bool PixelOf(double u, double v, int w, int h, int* x, int* y) {
  if (!(u > -0.5 && v > -0.5 && u < w - 0.5 && v < h - 0.5)) return false;
  *x = static_cast<int>(u + 0.5);
  *y = static_cast<int>(v + 0.5);
  return true;
}

}  // namespace

// 8 bytes a voxel: the tsdf in 16-bit fixed point, its weight (in units of
// 1/kWeightUnit of a full-confidence observation, ≤ max_weight ≤ 1000
// observations) and the colour's running mean in 8 bits
// a channel with its own count (≤ 255; observations near the surface only).
struct TsdfVolume::Block {
  std::int64_t bx = 0, by = 0, bz = 0;
  bool may_hold_surface = false;  // some observed voxel is behind a surface (tsdf < 0)
  std::array<std::int16_t, kBlockVoxels> tsdf;
  std::array<std::uint16_t, kBlockVoxels> weight{};
  std::array<std::array<std::uint8_t, 4>, kBlockVoxels> color{};  // B, G, R, count
  Block(std::int64_t x, std::int64_t y, std::int64_t z) : bx(x), by(y), bz(z) { tsdf.fill(kTsdfOne); }

  static constexpr std::int16_t kTsdfOne = 32767;
  float Tsdf(int i) const { return tsdf[i] * (1.f / kTsdfOne); }
  void SetTsdf(int i, float t) { tsdf[i] = static_cast<std::int16_t>(std::lround(std::clamp(t, -1.f, 1.f) * kTsdfOne)); }
  std::array<float, 4> Color(int i) const {
    const auto& c = color[i];
    return {static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]), static_cast<float>(c[3] > 0)};
  }
};

void TsdfOptions::Check() const {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw InvalidArgument(std::string("volume fusion: ") + what);
  };
  require(voxel_size >= 0 && std::isfinite(voxel_size), "voxel_size must be >= 0 (0 = automatic)");
  require(voxel_px > 0 && std::isfinite(voxel_px), "voxel_px must be > 0");
  require(truncation_voxels >= 1 && std::isfinite(truncation_voxels), "truncation_voxels must be >= 1");
  require(min_weight > 0 && std::isfinite(min_weight), "min_weight must be > 0");
  require(max_weight >= min_weight && max_weight <= 1000, "max_weight must be in [min_weight, 1000]");
  require(confidence_full >= 0 && std::isfinite(confidence_full), "confidence_full must be >= 0");
  require(max_jump > 0 && max_jump <= 2, "max_jump must be in (0, 2]");
  require(pixel_stride >= 1 && pixel_stride <= 16, "pixel_stride must be in [1, 16]");
}

double AutomaticVoxelSize(const FrameGeometry& g, const DepthMap& depth, double voxel_px) {
  std::vector<float> d;
  d.reserve(depth.depth().size());
  for (float z : depth.depth())
    if (z > 0 && std::isfinite(z)) d.push_back(z);
  if (d.empty()) throw GeometryError("volume fusion: the first depth map has no depth to size the voxels by");
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return voxel_px * d[d.size() / 2] / g.focal();
}

TsdfVolume::TsdfVolume(const TsdfOptions& options, double voxel_size) : o_(options), voxel_(voxel_size) {
  o_.Check();
  if (!(voxel_size > 0) || !std::isfinite(voxel_size))
    throw InvalidArgument("volume fusion: the voxel size must be > 0");
  truncation_ = o_.truncation_voxels * voxel_;
  stats_.voxel_size = voxel_;
  stats_.truncation = truncation_;
}

TsdfVolume::~TsdfVolume() = default;

const TsdfVolume::Block* TsdfVolume::Find(std::int64_t bx, std::int64_t by, std::int64_t bz) const {
  const auto it = index_.find(BlockKey(bx, by, bz));
  return it == index_.end() ? nullptr : blocks_[it->second].get();
}

// The blocks within the truncation distance of the frame's surface, created
// where missing (in key order, so that block indices do not depend on
// threads), as indices sorted by key.
std::vector<std::int32_t> TsdfVolume::BlocksNearSurface(const FrameGeometry& g, const DepthMap& depth) {
  const int W = depth.width(), H = depth.height(), s = o_.pixel_stride;
  const double block_side = kBlock * voxel_;
  const int steps = std::max(1, static_cast<int>(std::ceil(2 * truncation_ / (0.5 * block_side))));
  std::vector<std::vector<std::uint64_t>> rows((H + s - 1) / s);
  ParallelFor(0, static_cast<std::int64_t>(rows.size()), [&](std::int64_t r0, std::int64_t r1) {
    for (std::int64_t r = r0; r < r1; ++r) {
      const int y = static_cast<int>(r) * s;
      std::vector<std::uint64_t>& keys = rows[r];
      for (int x = 0; x < W; x += s) {
        const float d = depth.at(x, y);
        if (!(d > 0) || !std::isfinite(d)) continue;
        const Vec3d ray = g.Ray(x, y);
        const double per_depth = 1.0 / ray.norm();  // depth change per unit of ray length
        for (int k = 0; k <= steps; ++k) {
          const double along = -truncation_ + 2 * truncation_ * k / steps;
          const Vec3d X = g.center() + (d + along * per_depth) * ray;
          const Vec3d b = X / block_side;
          if (!(b.cwiseAbs().maxCoeff() < kMaxBlock - 1)) continue;  // also NaN
          keys.push_back(BlockKey(static_cast<std::int64_t>(std::floor(b.x())), static_cast<std::int64_t>(std::floor(b.y())),
                                  static_cast<std::int64_t>(std::floor(b.z()))));
        }
      }
      std::sort(keys.begin(), keys.end());
      keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    }
  });
  std::vector<std::uint64_t> keys;
  for (const auto& r : rows) keys.insert(keys.end(), r.begin(), r.end());
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<std::int32_t> near;
  near.reserve(keys.size());
  for (std::uint64_t key : keys) {
    auto [it, added] = index_.try_emplace(key, static_cast<std::int32_t>(blocks_.size()));
    if (added) {
      const auto c = [&](int shift) { return static_cast<std::int64_t>((key >> shift) & ((1u << 21) - 1)) - kKeyOffset; };
      blocks_.push_back(std::make_unique<Block>(c(42), c(21), c(0)));
    }
    near.push_back(it->second);
  }
  return near;
}

// Existing blocks not near the frame's surface that may hold a surface and
// whose centre the frame sees clearly in front of its depth: candidates for
// carving (blocks of free space only would stay free).
std::vector<std::int32_t> TsdfVolume::BlocksInFreeSpace(const FrameGeometry& g, const DepthMap& depth,
                                                        const std::vector<std::int32_t>& near) const {
  std::vector<char> is_near(blocks_.size(), 0);
  for (std::int32_t b : near) is_near[b] = 1;
  const double half_diagonal = 0.5 * std::sqrt(3.0) * kBlock * voxel_;
  std::vector<char> free(blocks_.size(), 0);
  ParallelFor(0, static_cast<std::int64_t>(blocks_.size()), [&](std::int64_t b0, std::int64_t b1) {
    for (std::int64_t b = b0; b < b1; ++b) {
      const Block& k = *blocks_[b];
      if (is_near[b] || !k.may_hold_surface) continue;  // nothing there to erase
      const Vec3d centre = (Vec3d(k.bx, k.by, k.bz) * kBlock + Vec3d::Constant(0.5 * (kBlock - 1))) * voxel_;
      double u, v;
      const double z = g.Project(centre, &u, &v);
      int x, y;
      if (z <= 0 || !PixelOf(u, v, depth.width(), depth.height(), &x, &y)) continue;
      const float d = depth.at(x, y);
      free[b] = d > 0 && (d - z) * g.Ray(u, v).norm() > truncation_ + half_diagonal;
    }
  });
  std::vector<std::int32_t> carve;
  for (std::size_t b = 0; b < free.size(); ++b)
    if (free[b]) carve.push_back(static_cast<std::int32_t>(b));
  return carve;
}

// The voxel's point X = (base + (x, y, z)) · voxel projects linearly:
// P [X; 1] = p0 + x·px + y·py + z·pz, so each voxel costs additions, one
// division and one square root (the ray length |X − C| / z turns the depth
// difference into a distance along the ray).
void TsdfVolume::UpdateBlock(Block& k, const FrameGeometry& g, const DepthMap& depth, const cv::Mat& image,
                             bool carve_only) const {
  const int W = depth.width(), H = depth.height();
  const int max_w = static_cast<int>(o_.max_weight * kWeightUnit), max_cw = std::min<int>(o_.max_weight, 255);
  const float* C = depth.has_confidence() && o_.confidence_full > 0 ? depth.confidence().data() : nullptr;
  const float inv_full = o_.confidence_full > 0 ? static_cast<float>(1 / o_.confidence_full) : 0.f;
  const Vec3d base = Vec3d(k.bx, k.by, k.bz) * (kBlock * voxel_);
  const Mat34d& P = g.P();
  const Vec3d p0 = P.leftCols<3>() * base + P.col(3);
  const Vec3d px = P.col(0) * voxel_, py = P.col(1) * voxel_, pz = P.col(2) * voxel_;
  const Vec3d c0 = base - g.center();
  const float* D = depth.depth().data();
  bool negative = k.may_hold_surface;
  for (int z = 0; z < kBlock; ++z)
    for (int y = 0; y < kBlock; ++y) {
      Vec3d p = p0 + y * py + z * pz;
      Vec3d r = c0 + Vec3d(0, y * voxel_, z * voxel_);
      for (int x = 0; x < kBlock; ++x, p += px, r.x() += voxel_) {
        const double zc = p.z();
        if (zc <= 0) continue;
        int ix, iy;
        if (!PixelOf(p.x() / zc, p.y() / zc, W, H, &ix, &iy)) continue;
        const std::size_t pixel = static_cast<std::size_t>(iy) * W + ix;
        const float d = D[pixel];
        if (!(d > 0)) continue;
        const double sdf = (d - zc) * r.norm() / zc;
        if (sdf < -truncation_ || (carve_only && sdf <= truncation_)) continue;
        const int i = VoxelIndex(x, y, z);
        const float t = static_cast<float>(std::min(1.0, sdf / truncation_));
        // This observation's weight: its confidence relative to confidence_full
        // (at most 1, at least 1/kWeightUnit). Beyond max_weight the past keeps
        // max_weight minus this observation's weight.
        const int w = C ? std::clamp(static_cast<int>(C[pixel] * inv_full * kWeightUnit + 0.5f), 1, kWeightUnit)
                        : kWeightUnit;
        const int w1 = std::min<int>(k.weight[i] + w, max_w);
        k.SetTsdf(i, ((w1 - w) * k.Tsdf(i) + w * t) / w1);
        k.weight[i] = static_cast<std::uint16_t>(w1);
        negative |= t < 0;
        if (!image.empty() && std::abs(sdf) < truncation_) {
          const std::uint8_t* bgr = image.ptr<std::uint8_t>(iy) + 3 * ix;
          std::array<std::uint8_t, 4>& col = k.color[i];
          const int cw1 = std::min<int>(col[3] + 1, max_cw);
          for (int ch = 0; ch < 3; ++ch)
            col[ch] = static_cast<std::uint8_t>(std::lround(((cw1 - 1) * col[ch] + bgr[ch]) / static_cast<float>(cw1)));
          col[3] = static_cast<std::uint8_t>(cw1);
        }
      }
    }
  k.may_hold_surface = negative;
}

void TsdfVolume::Integrate(const FrameGeometry& g, const DepthMap& depth, const cv::Mat& image) {
  if (depth.width() != g.width() || depth.height() != g.height())
    throw InvalidArgument("volume fusion: the depth map's size differs from its camera's");
  if (!image.empty() && (image.type() != CV_8UC3 || image.cols != g.width() || image.rows != g.height()))
    throw InvalidArgument("volume fusion: the image must be 8-bit BGR of the camera's size");
  const std::vector<std::int32_t> near = BlocksNearSurface(g, depth);
  std::vector<std::int32_t> carve;
  if (o_.carve) carve = BlocksInFreeSpace(g, depth, near);
  ParallelFor(0, static_cast<std::int64_t>(near.size() + carve.size()), [&](std::int64_t i0, std::int64_t i1) {
    for (std::int64_t i = i0; i < i1; ++i) {
      const bool carving = i >= static_cast<std::int64_t>(near.size());
      const std::int32_t b = carving ? carve[i - near.size()] : near[i];
      UpdateBlock(*blocks_[b], g, depth, image, carving);
    }
  });
  ++stats_.frames;
  stats_.blocks = static_cast<std::int64_t>(blocks_.size());
  stats_.updated_blocks += static_cast<std::int64_t>(near.size());
  stats_.carved_blocks += static_cast<std::int64_t>(carve.size());
  stats_.bytes = blocks_.size() * sizeof(Block);
}

namespace {

// A vertex on a grid edge: the edge's lower voxel and axis.
std::uint64_t EdgeKey(std::int64_t x, std::int64_t y, std::int64_t z, int axis) {
  constexpr std::int64_t off = std::int64_t{1} << 19;
  return (static_cast<std::uint64_t>(x + off) << 42) | (static_cast<std::uint64_t>(y + off) << 22) |
         (static_cast<std::uint64_t>(z + off) << 2) | static_cast<std::uint64_t>(axis);
}

// The colour at a crossing: the two ends' colours interpolated, or the one
// end that has a colour (BGR and a weight: 1 with a colour, 0 without).
std::array<float, 4> CrossingColor(const std::array<float, 4>& a, const std::array<float, 4>& b, float f) {
  const float wa = a[3] > 0 ? 1 - f : 0, wb = b[3] > 0 ? f : 0;
  if (wa + wb == 0) return {0, 0, 0, 0};
  std::array<float, 4> c;
  for (int ch = 0; ch < 3; ++ch) c[ch] = (wa * a[ch] + wb * b[ch]) / (wa + wb);
  c[3] = 1;
  return c;
}

// RGB for the mesh, grey where no observation gave a colour.
Rgb8 ToRgb(const std::array<float, 4>& bgrw) {
  if (!(bgrw[3] > 0)) return Rgb8(128, 128, 128);
  Rgb8 rgb;
  for (int ch = 0; ch < 3; ++ch) rgb[2 - ch] = static_cast<std::uint8_t>(std::lround(bgrw[ch] / bgrw[3]));
  return rgb;
}

// A crossing edge whose two values differ by more than max_jump: free space
// next to far behind a surface, an occlusion boundary rather than a surface.
bool JumpsAcrossAnEdge(const CubeSurface& surface, const std::array<float, 8>& value, float max_jump) {
  for (const CubeTriangle& t : surface.triangles)
    for (int e : t) {
      if (e == kCubeCentre) continue;
      const auto [c0, c1] = CubeEdgeCorners(e);
      if (std::abs(value[c0] - value[c1]) > max_jump) return true;
    }
  return false;
}

struct BlockSurface {
  std::vector<std::uint64_t> corners;  // 3 edge keys per triangle
  std::vector<Vec3f> positions;        // per corner
  std::vector<Rgb8> colors;            // per corner
  std::int64_t cubes = 0;
};

}  // namespace

TriangleMesh TsdfVolume::ExtractMesh() {
  // Blocks in key order: the mesh's vertex and face order is fixed.
  std::vector<std::pair<std::uint64_t, std::int32_t>> order(index_.begin(), index_.end());
  std::sort(order.begin(), order.end());
  std::vector<BlockSurface> parts(order.size());
  const float min_w = static_cast<float>(o_.min_weight * kWeightUnit), max_jump = static_cast<float>(o_.max_jump);
  ParallelFor(0, static_cast<std::int64_t>(order.size()), [&](std::int64_t b0, std::int64_t b1) {
    for (std::int64_t b = b0; b < b1; ++b) {
      const Block& k = *blocks_[order[b].second];
      // This block and its neighbours at +x, +y, +z (bit 0, 1, 2).
      std::array<const Block*, 8> nb{};
      for (int n = 0; n < 8; ++n) nb[n] = n == 0 ? &k : Find(k.bx + (n & 1), k.by + ((n >> 1) & 1), k.bz + (n >> 2));
      BlockSurface& out = parts[b];
      for (int z = 0; z < kBlock; ++z)
        for (int y = 0; y < kBlock; ++y)
          for (int x = 0; x < kBlock; ++x) {
            std::array<float, 8> value;
            std::array<float, 8> weight;
            std::array<std::array<float, 4>, 8> color;
            bool complete = true;
            for (int c = 0; c < 8 && complete; ++c) {
              const int cx = x + (c & 1), cy = y + ((c >> 1) & 1), cz = z + (c >> 2);
              const int n = (cx >= kBlock) | ((cy >= kBlock) << 1) | ((cz >= kBlock) << 2);
              const Block* blk = nb[n];
              if (!blk) { complete = false; break; }
              const int i = VoxelIndex(cx % kBlock, cy % kBlock, cz % kBlock);
              value[c] = blk->Tsdf(i);
              weight[c] = blk->weight[i];
              color[c] = blk->Color(i);
              complete = weight[c] >= min_w;
            }
            if (!complete) continue;
            const CubeSurface surface = CubeTriangles(value);
            if (surface.triangles.empty() || JumpsAcrossAnEdge(surface, value, max_jump)) continue;
            ++out.cubes;
            const std::int64_t gx = k.bx * kBlock + x, gy = k.by * kBlock + y, gz = k.bz * kBlock + z;
            auto crossing = [&](int e, Vec3d* p, std::array<float, 4>* c) {
              const auto [c0, c1] = CubeEdgeCorners(e);
              const float f = EdgeCrossing(value[c0], value[c1]);
              *p = Vec3d(gx + (c0 & 1), gy + ((c0 >> 1) & 1), gz + (c0 >> 2));
              (*p)[e / 4] += f;
              *c = CrossingColor(color[c0], color[c1], f);
            };
            for (const CubeTriangle& t : surface.triangles)
              for (int e : t) {
                Vec3d p = Vec3d::Zero();
                std::array<float, 4> col{};
                if (e != kCubeCentre) {
                  crossing(e, &p, &col);
                  const int c0 = CubeEdgeCorners(e)[0];
                  out.corners.push_back(EdgeKey(gx + (c0 & 1), gy + ((c0 >> 1) & 1), gz + (c0 >> 2), e / 4));
                } else {  // the mean of the loop's crossings
                  for (int ce : surface.centre_edges) {
                    Vec3d q;
                    std::array<float, 4> cc;
                    crossing(ce, &q, &cc);
                    p += q;
                    for (int ch = 0; ch < 4; ++ch) col[ch] += cc[ch];
                  }
                  const float n = static_cast<float>(surface.centre_edges.size());
                  p /= n;
                  for (float& ch : col) ch /= n;
                  out.corners.push_back(EdgeKey(gx, gy, gz, 3));
                }
                out.positions.push_back((p * voxel_).cast<float>());
                out.colors.push_back(ToRgb(col));
              }
          }
    }
  });
  TriangleMesh mesh;
  std::unordered_map<std::uint64_t, std::uint32_t> vertex_of;
  stats_.cubes = 0;
  for (const BlockSurface& part : parts) {
    stats_.cubes += part.cubes;
    for (std::size_t c = 0; c < part.corners.size(); c += 3) {
      TriangleMesh::Face face;
      for (int j = 0; j < 3; ++j) {
        auto [it, added] = vertex_of.try_emplace(part.corners[c + j], static_cast<std::uint32_t>(mesh.vertices.size()));
        if (added) {
          mesh.vertices.push_back(part.positions[c + j]);
          mesh.colors.push_back(part.colors[c + j]);
        }
        face[j] = it->second;
      }
      if (face[0] != face[1] && face[1] != face[2] && face[0] != face[2]) mesh.faces.push_back(face);
    }
  }
  stats_.triangles = static_cast<std::int64_t>(mesh.faces.size());
  return mesh;
}

}  // namespace v2m::tessellate

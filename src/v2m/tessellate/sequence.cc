#include "v2m/tessellate/sequence.h"

#include "v2m/core/error.h"
#include "v2m/tessellate/fate_image.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>

namespace v2m::tessellate {

FusionMode ParseFusionMode(const std::string& text) {
  if (text == "none") return FusionMode::kNone;
  if (text == "lift") return FusionMode::kLift;
  if (text == "filter") return FusionMode::kFilter;
  if (text == "volume") return FusionMode::kVolume;
  if (text == "graphcut") return FusionMode::kGraphCut;
  throw InvalidArgument("fusion mode '" + text + "': expected lift, filter, volume, graphcut or none");
}

const char* ToString(FusionMode mode) {
  switch (mode) {
    case FusionMode::kNone: return "none";
    case FusionMode::kLift: return "lift";
    case FusionMode::kFilter: return "filter";
    case FusionMode::kVolume: return "volume";
    case FusionMode::kGraphCut: return "graphcut";
  }
  return "?";
}

void SequenceOptions::Check() const {
  rtdqt.Check();
  lift.Check();
  filter.Check();
  if (!(vertex_fusion.eps > 0)) throw InvalidArgument("vertex fusion eps must be > 0");
  volume.Check();
  graph_cut.Check();
  cleanup.Check();
}

nlohmann::json VolumeJson(const FusedModel& m) {
  nlohmann::json j = nlohmann::json::object();
  if (m.volume.frames > 0)
    j["volume"] = {{"frames", m.volume.frames},
                   {"voxel_size", m.volume.voxel_size},
                   {"truncation", m.volume.truncation},
                   {"blocks", m.volume.blocks},
                   {"voxel_bytes", m.volume.bytes},
                   {"updated_blocks", m.volume.updated_blocks},
                   {"carved_blocks", m.volume.carved_blocks},
                   {"surface_cubes", m.volume.cubes},
                   {"triangles", m.volume.triangles}};
  if (m.graph_cut.frames > 0) j["graph_cut"] = ToJson(m.graph_cut);
  if (m.cleaned) j["cleanup"] = ToJson(m.cleanup);
  return j;
}

nlohmann::json ToJson(const FrameReport& r) {
  return {{"name", r.name},
          {"index", r.index},
          {"skipped", r.skipped},
          {"pixels", r.pixels},
          {"triangles", r.triangles},
          {"surface", r.surface},
          {"vertices", r.vertices},
          {"dropped", {{"no_depth", r.dropped_no_depth}, {"discontinuity", r.dropped_discontinuity},
                       {"holes", r.dropped_holes}, {"degenerate", r.dropped_degenerate}}},
          {"splits", r.splits},
          {"forced_splits", r.forced_splits},
          {"relocated", r.relocated},
          {"max_generation", r.max_generation},
          {"kept", r.kept},
          {"redundant", r.redundant},
          {"occluded", r.occluded},
          {"unreliable", r.unreliable},
          {"uncertain", r.uncertain},
          {"planes", r.planes},
          {"plane_vertices", r.plane_vertices},
          {"fused_vertices", r.fused_vertices},
          {"collapsed_faces", r.collapsed_faces},
          {"rtdqt_s", r.rtdqt_seconds},
          {"fusion_s", r.fusion_seconds}};
}

nlohmann::json ToJson(const SequenceTotals& t) {
  return {{"frames", t.frames},       {"skipped", t.skipped},         {"triangles_in", t.triangles_in},
          {"kept", t.kept},           {"redundant", t.redundant},     {"occluded", t.occluded},
          {"unreliable", t.unreliable}, {"uncertain", t.uncertain},   {"fused_vertices", t.fused_vertices},
          {"collapsed_faces", t.collapsed_faces}, {"rtdqt_s", t.rtdqt_seconds}, {"fusion_s", t.fusion_seconds},
          {"finish_s", t.finish_seconds}};
}

namespace {
double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}
}  // namespace

SequenceFuser::SequenceFuser(const SequenceOptions& options, std::vector<Camera> sequence)
    : o_(options), sequence_(std::move(sequence)) {
  o_.Check();
  if (o_.fusion == FusionMode::kLift) lift_ = std::make_unique<LiftFuser>(o_.lift);
  if (o_.fusion == FusionMode::kFilter) {
    if (sequence_.empty()) throw InvalidArgument("tessellate: the filter fusion needs the cameras of the sequence");
    filter_ = std::make_unique<ViewCentredFilter>(o_.filter, sequence_);
  }
  if (o_.fusion == FusionMode::kGraphCut) graph_cut_ = std::make_unique<DelaunayGraphCut>(o_.graph_cut);
}

SequenceFuser::~SequenceFuser() = default;

FrameReport SequenceFuser::AddFrame(const ReferenceFrame& frame, TriangleMesh* frame_mesh, cv::Mat* fate_image) {
  FrameReport r;
  r.name = frame.name;
  r.index = frame.index;
  r.pixels = static_cast<std::int64_t>(frame.depth.width()) * frame.depth.height();
  const int report = static_cast<int>(model_.frames.size());
  if (frame_mesh) *frame_mesh = TriangleMesh{};
  const FrameGeometry geometry(frame.camera, "frame " + frame.name);
  if (frame.depth.empty() || frame.depth.Density() == 0) {
    r.skipped = true;
    model_.frames.push_back(r);
    filter_model_.push_back(-1);
    return r;
  }
  if (!frame.image.empty() && (frame.image.cols != frame.depth.width() || frame.image.rows != frame.depth.height()))
    throw InvalidArgument("frame " + frame.name + ": the image is " + std::to_string(frame.image.cols) + "x" +
                          std::to_string(frame.image.rows) + " but the depth map " +
                          std::to_string(frame.depth.width()) + "x" + std::to_string(frame.depth.height()));
  if (o_.fusion == FusionMode::kVolume || o_.fusion == FusionMode::kGraphCut) {
    if (o_.fusion == FusionMode::kVolume) Integrate(frame, geometry, &r);
    else GatherPoints(frame, geometry, &r);
    model_.frames.push_back(r);
    filter_model_.push_back(-1);
    return r;
  }
  auto t0 = std::chrono::steady_clock::now();
  Tessellation tess = Tessellate(frame.depth, geometry, o_.rtdqt);
  r.rtdqt_seconds = Seconds(t0);
  r.triangles = static_cast<std::int64_t>(tess.triangles.size());
  r.splits = tess.splits;
  r.forced_splits = tess.forced_splits;
  r.relocated = tess.relocated;
  for (const auto& t : tess.triangles) {
    r.max_generation = std::max<int>(r.max_generation, t.generation);
    switch (t.status) {
      case TriangleStatus::kSurface: ++r.surface; break;
      case TriangleStatus::kNoDepth: ++r.dropped_no_depth; break;
      case TriangleStatus::kDiscontinuity: ++r.dropped_discontinuity; break;
      case TriangleStatus::kHoles: ++r.dropped_holes; break;
      case TriangleStatus::kDegenerate: ++r.dropped_degenerate; break;
    }
  }
  t0 = std::chrono::steady_clock::now();
  std::vector<TriangleFate> fate(tess.triangles.size(), TriangleFate::kNotSurface);
  int filter_id = -1;
  if (o_.fusion == FusionMode::kLift) {
    const LiftResult lr = lift_->AddFrame(tess, geometry, static_cast<std::uint64_t>(frame.index));
    fate = lr.fate;
    r.kept = lr.kept;
    r.redundant = lr.redundant;
    r.occluded = lr.occluded;
    r.planes = lr.planes;
    r.plane_vertices = lr.plane_vertices;
  } else if (o_.fusion == FusionMode::kNone) {
    for (std::size_t t = 0; t < tess.triangles.size(); ++t)
      if (tess.triangles[t].surface()) fate[t] = TriangleFate::kKept;
    r.kept = r.surface;
  } else {
    filter_id = filter_->AddModel(frame.index, tess, frame.image, frame.depth);
    fate = filter_->fates(filter_id);
    const FilterCounts c = filter_->counts(filter_id);
    r.unreliable = c.unreliable;
    r.kept = c.kept;
  }
  if (o_.fusion != FusionMode::kFilter) Accumulate(tess, frame.image, fate, report, geometry, &r);
  r.fusion_seconds = Seconds(t0);
  if (frame_mesh) *frame_mesh = ToMesh(tess, frame.image);
  if (fate_image) *fate_image = FateImage(tess, fate, frame.image);
  r.vertices = 0;
  {
    std::vector<std::uint8_t> used(tess.vertices.size(), 0);
    for (const auto& t : tess.triangles)
      if (t.surface())
        for (std::int32_t v : t.v) used[v] = 1;
    r.vertices = std::count(used.begin(), used.end(), 1);
  }
  model_.frames.push_back(r);
  filter_model_.push_back(filter_id);
  return r;
}

// The volume is created at the first frame with depth, its voxel size
// resolved from that frame when automatic.
void SequenceFuser::Integrate(const ReferenceFrame& frame, const FrameGeometry& geometry, FrameReport* r) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!volume_) {
    const double voxel = o_.volume.voxel_size > 0 ? o_.volume.voxel_size
                                                  : AutomaticVoxelSize(geometry, frame.depth, o_.volume.voxel_px);
    volume_ = std::make_unique<TsdfVolume>(o_.volume, voxel);
  }
  cv::Mat image = frame.image;
  if (!image.empty() && image.type() != CV_8UC3) image = cv::Mat();  // grey vertices rather than a failure
  volume_->Integrate(geometry, frame.depth, image);
  r->fusion_seconds = Seconds(t0);
}

void SequenceFuser::GatherPoints(const ReferenceFrame& frame, const FrameGeometry& geometry, FrameReport* r) {
  const auto t0 = std::chrono::steady_clock::now();
  cv::Mat image = frame.image;
  if (!image.empty() && image.type() != CV_8UC3) image = cv::Mat();  // grey vertices rather than a failure
  graph_cut_->AddFrame(geometry, frame.depth, image);
  r->fusion_seconds = Seconds(t0);
}

void SequenceFuser::Accumulate(const Tessellation& tess, const cv::Mat& image, const std::vector<TriangleFate>& fate,
                               int report, const FrameGeometry& geometry, FrameReport* r) {
  TriangleMesh& mesh = model_.mesh;
  const bool fuse = o_.vertex_fusion.enabled && o_.fusion == FusionMode::kLift;
  // Vertices of the kept triangles.
  std::vector<std::int32_t> local(tess.vertices.size(), -1);
  std::vector<std::int32_t> used;
  for (std::size_t t = 0; t < tess.triangles.size(); ++t)
    if (fate[t] == TriangleFate::kKept)
      for (std::int32_t v : tess.triangles[t].v)
        if (local[v] < 0) {
          local[v] = static_cast<std::int32_t>(used.size());
          used.push_back(v);
        }
  std::vector<std::int64_t> snap(used.size(), -1);  // global id of the old vertex
  if (fuse && !fusion_window_.empty() && !used.empty()) {
    std::vector<float> depths;
    for (std::int32_t v : used) depths.push_back(tess.vertices[v].depth);
    std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
    const double cell = std::max(1e-9, o_.vertex_fusion.eps * depths[depths.size() / 2]);
    auto key = [](long x, long y, long z) {
      return (static_cast<std::uint64_t>(x) * 73856093ull) ^ (static_cast<std::uint64_t>(y) * 19349663ull) ^
             (static_cast<std::uint64_t>(z) * 83492791ull);
    };
    auto c = [&](double v) { return static_cast<long>(std::floor(v / cell)); };
    std::unordered_map<std::uint64_t, std::vector<std::pair<std::uint32_t, Vec3d>>> grid;
    for (const auto& w : fusion_window_)
      for (std::size_t i = 0; i < w.ids.size(); ++i)
        grid[key(c(w.points[i].x()), c(w.points[i].y()), c(w.points[i].z()))].push_back({w.ids[i], w.points[i]});
    for (std::size_t i = 0; i < used.size(); ++i) {
      const TessVertex& v = tess.vertices[used[i]];
      const double limit = o_.vertex_fusion.eps * v.depth;
      const long reach = static_cast<long>(std::ceil(limit / cell));
      double best = limit;
      for (long z = c(v.point.z()) - reach; z <= c(v.point.z()) + reach; ++z)
        for (long y = c(v.point.y()) - reach; y <= c(v.point.y()) + reach; ++y)
          for (long x = c(v.point.x()) - reach; x <= c(v.point.x()) + reach; ++x) {
            auto it = grid.find(key(x, y, z));
            if (it == grid.end()) continue;
            for (const auto& [id, p] : it->second) {
              const double d = (p - v.point).norm();
              if (d < best || (d == best && snap[i] >= 0 && id < snap[i])) {
                best = d;
                snap[i] = id;
              }
            }
          }
    }
    // Undo snaps that flip a face (a few rounds).
    for (int round = 0; round < 3; ++round) {
      bool changed = false;
      for (std::size_t t = 0; t < tess.triangles.size(); ++t) {
        if (fate[t] != TriangleFate::kKept) continue;
        const auto& tri = tess.triangles[t];
        Vec3d p[3], q[3];
        bool any = false;
        for (int k = 0; k < 3; ++k) {
          const std::int32_t li = local[tri.v[k]];
          p[k] = tess.vertices[tri.v[k]].point;
          q[k] = snap[li] >= 0 ? mesh.vertices[snap[li]].cast<double>() : p[k];
          any = any || snap[li] >= 0;
        }
        if (!any) continue;
        const Vec3d n0 = (p[1] - p[0]).cross(p[2] - p[0]), n1 = (q[1] - q[0]).cross(q[2] - q[0]);
        const bool collapsed = snap[local[tri.v[0]]] >= 0 &&
                               (snap[local[tri.v[0]]] == snap[local[tri.v[1]]] || snap[local[tri.v[0]]] == snap[local[tri.v[2]]]);
        const bool collapsed2 = snap[local[tri.v[1]]] >= 0 && snap[local[tri.v[1]]] == snap[local[tri.v[2]]];
        if (collapsed || collapsed2) continue;  // dropped below
        if (n0.dot(n1) <= 0) {
          for (int k = 0; k < 3; ++k) snap[local[tri.v[k]]] = -1;
          changed = true;
        }
      }
      if (!changed) break;
    }
  }
  // Global ids.
  std::vector<std::uint32_t> gid(used.size());
  WindowVertices window;
  for (std::size_t i = 0; i < used.size(); ++i) {
    const TessVertex& v = tess.vertices[used[i]];
    if (snap[i] >= 0) {
      gid[i] = static_cast<std::uint32_t>(snap[i]);
      ++r->fused_vertices;
    } else {
      gid[i] = static_cast<std::uint32_t>(mesh.vertices.size());
      mesh.vertices.push_back(v.point.cast<float>());
      mesh.colors.push_back(ColorAt(image, v.x, v.y));
    }
    if (fuse) {
      window.ids.push_back(gid[i]);
      window.points.push_back(mesh.vertices[gid[i]].cast<double>());
    }
  }
  for (std::size_t t = 0; t < tess.triangles.size(); ++t) {
    if (fate[t] != TriangleFate::kKept) continue;
    const auto& tri = tess.triangles[t];
    TriangleMesh::Face f{gid[local[tri.v[0]]], gid[local[tri.v[1]]], gid[local[tri.v[2]]]};
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) {
      ++r->collapsed_faces;
      continue;
    }
    const TessVertex &a = tess.vertices[tri.v[0]], &b = tess.vertices[tri.v[1]], &c = tess.vertices[tri.v[2]];
    if (static_cast<std::int64_t>(b.x - a.x) * (c.y - a.y) - static_cast<std::int64_t>(b.y - a.y) * (c.x - a.x) > 0)
      std::swap(f[1], f[2]);
    mesh.faces.push_back(f);
    model_.face_frame.push_back(report);
  }
  (void)geometry;
  if (fuse) {
    fusion_window_.push_back(std::move(window));
    while (static_cast<int>(fusion_window_.size()) > o_.lift.window) fusion_window_.pop_front();
  }
}

FusedModel SequenceFuser::Finish() {
  const auto t0 = std::chrono::steady_clock::now();
  if (o_.fusion == FusionMode::kFilter) {
    filter_->Run();
    std::vector<std::int32_t> face_model;
    model_.mesh = filter_->KeptMesh(&face_model);
    std::vector<int> report_of_model(filter_->model_count(), -1);
    for (std::size_t r = 0; r < filter_model_.size(); ++r)
      if (filter_model_[r] >= 0) report_of_model[filter_model_[r]] = static_cast<int>(r);
    model_.face_frame.clear();
    for (std::int32_t m : face_model) model_.face_frame.push_back(report_of_model[m]);
    for (std::size_t r = 0; r < filter_model_.size(); ++r) {
      if (filter_model_[r] < 0) continue;
      const FilterCounts c = filter_->counts(filter_model_[r]);
      FrameReport& fr = model_.frames[r];
      fr.kept = c.kept;
      fr.unreliable = c.unreliable;
      fr.uncertain = c.uncertain;
      fr.redundant = c.redundant;
    }
  }
  if (o_.fusion == FusionMode::kVolume && volume_) {
    model_.mesh = volume_->ExtractMesh();
    model_.volume = volume_->stats();
    model_.face_frame.assign(model_.mesh.faces.size(), -1);
    volume_.reset();  // the voxels are not needed any more
  }
  if (o_.fusion == FusionMode::kGraphCut && graph_cut_) {
    model_.mesh = graph_cut_->ExtractSurface();
    model_.graph_cut = graph_cut_->stats();
    model_.face_frame.assign(model_.mesh.faces.size(), -1);
    graph_cut_.reset();
  }
  if (o_.clean && !model_.mesh.empty()) {
    model_.mesh = CleanMesh(std::move(model_.mesh), o_.cleanup, &model_.cleanup);
    model_.cleaned = true;
    model_.face_frame.assign(model_.mesh.faces.size(), -1);
  }
  SequenceTotals& t = model_.totals;
  t = SequenceTotals{};
  for (const FrameReport& r : model_.frames) {
    ++t.frames;
    t.skipped += r.skipped;
    t.triangles_in += r.surface;
    t.kept += r.kept;
    t.redundant += r.redundant;
    t.occluded += r.occluded;
    t.unreliable += r.unreliable;
    t.uncertain += r.uncertain;
    t.fused_vertices += r.fused_vertices;
    t.collapsed_faces += r.collapsed_faces;
    t.rtdqt_seconds += r.rtdqt_seconds;
    t.fusion_seconds += r.fusion_seconds;
  }
  t.finish_seconds = Seconds(t0);
  return std::move(model_);
}

}  // namespace v2m::tessellate

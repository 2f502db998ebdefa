// The tessellation stage over a stream of reference frames: RTDQT per frame,
// then one of three fusion modes, accumulating the fused mesh.
//
//   none    every frame's surface triangles are kept (the union; the
//           "before fusion" baseline);
//   lift    LIFT (lift.h) against the last `window` frames, as the frames
//           stream in: cost per frame O(pixels · window), flat over the
//           sequence; optional vertex fusion (below);
//   filter  the view-centred filtering (view_filter.h): reliability per frame
//           as it streams in, uncertainty and redundancy over all models in
//           Finish() (a global, non-incremental pass, as in the paper);
//   volume  volumetric fusion (tsdf_volume.h): each depth map is integrated
//           into a sparse signed-distance volume as it streams in (no RTDQT),
//           and Finish() extracts its zero level set — one surface, whatever
//           the number of frames that saw it;
//   graphcut  a Delaunay tetrahedralisation of the depth maps' points and a
//           visibility graph cut (delaunay_graph_cut.h): the points are
//           gathered as the frames stream in (no RTDQT), and Finish() labels
//           the tetrahedra inside / outside — one surface that closes the
//           holes of the depth maps with large triangles.
//
// With `clean`, Finish() cleans the fused mesh (mesh_cleanup.h: small
// components, small holes, decimation). Decimation and hole filling do not
// keep the faces' frames: face_frame then holds −1 for every face.
//
// Vertex fusion (LIFT extension 3, spec §3.2.3; ENG details): every vertex of
// the new frame's kept triangles snaps onto the nearest vertex of the kept
// triangles of the window frames when closer than eps · its depth; the
// snapped vertices are shared (the seam is welded, fewer vertices). Faces
// that collapse are dropped; a snap that would flip a face is undone.
#pragma once

#include "v2m/core/camera.h"
#include "v2m/core/triangle_mesh.h"
#include "v2m/tessellate/delaunay_graph_cut.h"
#include "v2m/tessellate/frame.h"
#include "v2m/tessellate/lift.h"
#include "v2m/tessellate/mesh_cleanup.h"
#include "v2m/tessellate/rtdqt.h"
#include "v2m/tessellate/tsdf_volume.h"
#include "v2m/tessellate/view_filter.h"

#include <nlohmann/json_fwd.hpp>

#include <deque>
#include <memory>
#include <string>
#include <vector>

namespace v2m::tessellate {

enum class FusionMode { kNone, kLift, kFilter, kVolume, kGraphCut };
// "none" / "lift" / "filter" / "volume" / "graphcut"; throws InvalidArgument otherwise.
FusionMode ParseFusionMode(const std::string& text);
const char* ToString(FusionMode mode);

struct VertexFusionOptions {
  bool enabled = false;
  double eps = 0.005;  // relative to the vertex depth
};

struct SequenceOptions {
  RtdqtOptions rtdqt;
  FusionMode fusion = FusionMode::kLift;
  LiftOptions lift;
  FilterOptions filter;
  VertexFusionOptions vertex_fusion;
  TsdfOptions volume;
  GraphCutOptions graph_cut;
  bool clean = false;
  CleanupOptions cleanup;
  void Check() const;  // throws InvalidArgument
};

struct FrameReport {
  std::string name;
  int index = 0;
  bool skipped = false;  // a depth map without any depth
  std::int64_t pixels = 0;
  std::int64_t triangles = 0;  // active RTDQT triangles
  std::int64_t surface = 0;    // of them consistent with the surface (the frame's mesh)
  std::int64_t vertices = 0;   // vertices of the frame's mesh
  std::int64_t dropped_no_depth = 0, dropped_discontinuity = 0, dropped_holes = 0, dropped_degenerate = 0;
  std::int64_t splits = 0, forced_splits = 0, relocated = 0;
  int max_generation = 0;
  std::int64_t kept = 0, redundant = 0, occluded = 0, unreliable = 0, uncertain = 0;
  int planes = 0;
  std::int64_t plane_vertices = 0, fused_vertices = 0, collapsed_faces = 0;
  double rtdqt_seconds = 0, fusion_seconds = 0;
};

struct SequenceTotals {
  std::int64_t frames = 0, skipped = 0;
  std::int64_t triangles_in = 0;  // surface triangles of all frames
  std::int64_t kept = 0, redundant = 0, occluded = 0, unreliable = 0, uncertain = 0;
  std::int64_t fused_vertices = 0, collapsed_faces = 0;
  double rtdqt_seconds = 0, fusion_seconds = 0, finish_seconds = 0;
};

struct FusedModel {
  TriangleMesh mesh;                   // with vertex colours
  std::vector<std::int32_t> face_frame;  // per face: index into `frames` (−1: not known, see above)
  std::vector<FrameReport> frames;     // one per AddFrame call, final counts
  SequenceTotals totals;
  TsdfStats volume;                    // volume mode
  GraphCutStats graph_cut;             // graphcut mode
  bool cleaned = false;
  CleanupStats cleanup;                // with clean
};

// The volume's, the graph cut's and the clean-up's figures: {"volume": …,
// "graph_cut": …, "cleanup": …}, each only when it ran (an empty object when
// none did).
nlohmann::json VolumeJson(const FusedModel& model);

nlohmann::json ToJson(const FrameReport& report);
nlohmann::json ToJson(const SequenceTotals& totals);

class SequenceFuser {
 public:
  // `sequence` = the cameras of the whole posed sequence, indexed by
  // ReferenceFrame::index (needed by the filter mode; may be empty otherwise).
  SequenceFuser(const SequenceOptions& options, std::vector<Camera> sequence = {});
  ~SequenceFuser();

  // Tessellates and fuses one reference frame. `frame_mesh`, when given, gets
  // the frame's RTDQT mesh (its surface triangles, before fusion);
  // `fate_image` the picture of its triangles' fates (fate_image.h; in filter
  // mode only the reliability test has run at this point).
  FrameReport AddFrame(const ReferenceFrame& frame, TriangleMesh* frame_mesh = nullptr, cv::Mat* fate_image = nullptr);

  // The fused mesh (after the global filter pass in filter mode).
  FusedModel Finish();

 private:
  struct WindowVertices {
    std::vector<std::uint32_t> ids;  // global vertex ids
    std::vector<Vec3d> points;
  };
  void Integrate(const ReferenceFrame& frame, const FrameGeometry& geometry, FrameReport* r);
  void GatherPoints(const ReferenceFrame& frame, const FrameGeometry& geometry, FrameReport* r);
  void Accumulate(const Tessellation& tess, const cv::Mat& image, const std::vector<TriangleFate>& fate, int report,
                  const FrameGeometry& geometry, FrameReport* r);

  SequenceOptions o_;
  std::vector<Camera> sequence_;
  std::unique_ptr<LiftFuser> lift_;
  std::unique_ptr<ViewCentredFilter> filter_;
  std::unique_ptr<TsdfVolume> volume_;
  std::unique_ptr<DelaunayGraphCut> graph_cut_;
  std::vector<int> filter_model_;  // per report: the filter's model id or −1
  std::deque<WindowVertices> fusion_window_;
  FusedModel model_;
};

}  // namespace v2m::tessellate

#include "v2m/tessellate/tessellate_job.h"

#include "v2m/core/atomic_file.h"
#include "v2m/core/error.h"
#include "v2m/core/interrupt.h"
#include "v2m/core/logging.h"
#include "v2m/core/progress.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/image_io.h"
#include "v2m/io/ply.h"
#include "v2m/io/pose_source.h"
#include "v2m/tessellate/duplication.h"
#include "v2m/tessellate/layer_components.h"
#include "v2m/tessellate/layer_consolidation.h"
#include "v2m/tessellate/mesh_cleanup.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <set>

namespace v2m::tessellate {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

fs::path ConfidenceFileFor(const fs::path& dir, const std::string& stem) {
  for (const char* ext : {".conf.bin", ".conf.pfm"})
    if (fs::exists(dir / (stem + ext))) return dir / (stem + ext);
  return {};
}

std::string StemOfDepthFile(const std::string& name) {
  for (const char* ext : {".depth.bin", ".conf.bin", ".conf.pfm", ".pfm", ".bin"}) {
    const std::string e = ext;
    if (name.size() > e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0)
      return name.substr(0, name.size() - e.size());
  }
  return {};
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

std::string Stem(const SparseImage& image) { return fs::path(image.name).stem().string(); }

// The posed images in natural order of their names, with their cameras.
struct PosedSequence {
  std::vector<SparseImage> images;
  std::vector<Camera> cameras;
};

PosedSequence LoadPosedSequence(const TessellateJobOptions& o) {
  const SparseModel model = io::LoadPoses(io::PoseSource::Parse(o.poses), o.images);
  PosedSequence seq;
  for (const auto& [id, image] : model.images) seq.images.push_back(image);
  if (seq.images.empty()) throw InvalidArgument("--poses " + o.poses + ": no posed images");
  std::sort(seq.images.begin(), seq.images.end(),
            [](const SparseImage& a, const SparseImage& b) { return io::NaturalLess(a.name, b.name); });
  for (const SparseImage& image : seq.images) seq.cameras.push_back(model.CameraOf(image.id));
  return seq;
}

// The reference frames' indices; every one must have a depth map. Warns about
// depth maps without a posed image.
std::vector<int> ReferenceFrames(const TessellateJobOptions& o, const PosedSequence& seq) {
  std::set<std::string> depth_stems;
  for (const auto& entry : fs::directory_iterator(o.depth)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".conf.") != std::string::npos) continue;
    const std::string stem = StemOfDepthFile(name);
    if (!stem.empty()) depth_stems.insert(stem);
  }
  if (depth_stems.empty())
    throw IoError("--depth " + o.depth.string() + ": no depth maps (<stem>.depth.bin or <stem>.pfm)");
  std::vector<int> reference;
  for (int i = o.first; i < static_cast<int>(seq.images.size()); i += o.every) {
    if (o.max_frames >= 0 && static_cast<int>(reference.size()) >= o.max_frames) break;
    reference.push_back(i);
  }
  if (reference.empty())
    throw InvalidArgument("--first " + std::to_string(o.first) + ": the sequence has only " +
                          std::to_string(seq.images.size()) + " posed images");
  std::vector<int> with_depth;
  for (int i : reference) {
    const std::string stem = Stem(seq.images[i]);
    if (!io::FindDepthMap(o.depth, stem).empty()) {
      with_depth.push_back(i);
    } else if (o.skip_missing_depth) {
      V2M_LOG_WARN("tessellate: frame {} has no depth map (skipped)", seq.images[i].name);
    } else {
      throw IoError("--depth " + o.depth.string() + ": no depth map for frame " + seq.images[i].name +
                    " (looked for " + stem + ".depth.bin, " + stem + ".pfm); the folder has " +
                    std::to_string(depth_stems.size()) + " depth maps for " + std::to_string(seq.images.size()) +
                    " posed images");
    }
  }
  std::set<std::string> posed_stems;
  for (const SparseImage& image : seq.images) posed_stems.insert(Stem(image));
  std::size_t unposed = 0;
  for (const std::string& s : depth_stems) unposed += !posed_stems.count(s);
  if (unposed)
    V2M_LOG_WARN("tessellate: {} of the {} depth maps in {} have no posed image (ignored)", unposed, depth_stems.size(),
                 o.depth.string());
  return with_depth;
}

std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

ReferenceFrame LoadReferenceFrame(const TessellateJobOptions& o, const PosedSequence& seq, int i) {
  const SparseImage& image = seq.images[i];
  ReferenceFrame frame;
  frame.name = Stem(image);
  frame.index = i;
  frame.camera = seq.cameras[i];
  const fs::path depth_path = io::FindDepthMap(o.depth, frame.name);
  frame.depth = io::ReadDepthMap(depth_path);
  const fs::path conf_path = ConfidenceFileFor(o.depth, frame.name);
  if (!conf_path.empty()) io::ReadConfidenceInto(conf_path, frame.depth);
  const int W = frame.camera.intrinsics.width, H = frame.camera.intrinsics.height;
  if (frame.depth.width() != W || frame.depth.height() != H)
    throw FormatError(depth_path.string() + ": the depth map is " + SizeText(frame.depth.width(), frame.depth.height()) +
                      " but the camera of " + image.name + " is " + SizeText(W, H));
  const fs::path image_path = o.images / image.name;
  frame.image = io::ReadImage(image_path);
  if (frame.image.cols != W || frame.image.rows != H)
    throw FormatError(image_path.string() + ": the image is " + SizeText(frame.image.cols, frame.image.rows) +
                      " but its camera " + SizeText(W, H));
  return frame;
}

// Two readings of the layers: by the frame each face came from (issue 5's
// measure; faces of one frame never count twice), and by face (every face
// its own layer: any two faces stacked within τ count, whatever made them —
// the only reading for a volume or cleaned mesh, whose faces have no frame).
json DuplicationJson(const FusedModel& fused, const std::vector<double>& tolerances) {
  std::vector<std::int32_t> by_face(fused.face_frame.size());
  std::iota(by_face.begin(), by_face.end(), 0);
  const bool frames_known =
      std::none_of(fused.face_frame.begin(), fused.face_frame.end(), [](std::int32_t f) { return f < 0; });
  json dup = json::array();
  for (double tau : tolerances) {
    DuplicationOptions d;
    d.tolerance = tau;
    const DuplicationResult df = MeasureDuplicatedSurface(fused.mesh, by_face, d);
    json entry = {{"tolerance", tau}, {"fraction_by_face", df.duplicated_fraction}, {"mean_layers_by_face", df.mean_layers},
                  {"samples", df.samples}, {"duplicated_by_face", df.duplicated}};
    if (frames_known) {
      const DuplicationResult dr = MeasureDuplicatedSurface(fused.mesh, fused.face_frame, d);
      entry.update({{"fraction", dr.duplicated_fraction}, {"mean_layers", dr.mean_layers}, {"duplicated", dr.duplicated}});
    }
    dup.push_back(entry);
  }
  return dup;
}

// Per face of a layered mesh its depth uncertainty: a fraction of the
// distance to the camera of its frame (layer_consolidation.h).
std::vector<double> FaceUncertainty(const TriangleMesh& mesh, const std::vector<std::int32_t>& face_frame,
                                    const std::vector<Vec3d>& centre, double fraction) {
  std::vector<double> sigma;
  sigma.reserve(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    const Vec3d centroid = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]).cast<double>() / 3;
    sigma.push_back(fraction * (centroid - centre[face_frame[f]]).norm());
  }
  return sigma;
}

// The clean-up of LIFT's layered mesh: small components as pieces of
// layers that meet within their depth uncertainty (layer_components.h) —
// by shared vertices every frame's piece would count as a fragment (57 % of
// the demo flight's area went) — then holes and decimation (mesh_cleanup.h).
json CleanLiftMesh(const TessellateJobOptions& o, const std::vector<Vec3d>& centre, FusedModel* fused) {
  std::vector<double> reach = FaceUncertainty(fused->mesh, fused->face_frame, centre,
                                              o.sequence.lift.consolidation.depth_uncertainty);
  LayerComponentStats components;
  RemoveSmallLayeredComponents(&fused->mesh, &fused->face_frame, &reach, o.sequence.cleanup.min_component_fraction,
                               &components);
  CleanupOptions cleanup = o.sequence.cleanup;
  cleanup.min_component_fraction = 0;  // done above
  fused->mesh = CleanMesh(std::move(fused->mesh), cleanup, &fused->cleanup);
  fused->cleaned = true;
  fused->face_frame.assign(fused->mesh.faces.size(), -1);  // decimation and hole filling keep no frames
  return {{"components_in", components.components_in},
          {"components_removed", components.components_removed},
          {"faces_removed", components.faces_removed},
          {"area_in", components.area_in},
          {"area_removed", components.area_removed}};
}

// LIFT's fused mesh, still in its frames' layers (the fuser did not clean
// it): the coincident layers merged (LiftOptions::consolidate), the layers
// measured while the faces still know their frame, then the clean-up the
// sequence options ask for. Returns the summary's entries for these steps.
json FinishLift(const TessellateJobOptions& o, const PosedSequence& seq, FusedModel* fused) {
  const auto t0 = std::chrono::steady_clock::now();
  json extra = json::object();
  std::vector<Vec3d> centre;  // per frame report
  for (const FrameReport& r : fused->frames) centre.push_back(FrameGeometry(seq.cameras[r.index]).center());
  if (o.sequence.lift.consolidate && !fused->mesh.empty()) {
    LayerConsolidationStats stats;
    std::vector<std::int32_t> face_frame;
    fused->mesh = ConsolidateLayers(fused->mesh, fused->face_frame, centre, o.sequence.lift.consolidation, &face_frame,
                                    &stats);
    fused->face_frame = std::move(face_frame);
    extra["layer_consolidation"] = ToJson(stats);
  }
  if (o.sequence.clean && !fused->mesh.empty()) {
    // The clean-up forgets the faces' frames: the by-frame reading is taken now.
    if (!o.duplication.empty()) extra["duplicated_surface_before_cleanup"] = DuplicationJson(*fused, o.duplication);
    extra["layer_components"] = CleanLiftMesh(o, centre, fused);
  }
  fused->totals.finish_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return extra;
}

json SummaryJson(const TessellateJobOptions& o, const PosedSequence& seq, const FusedModel& fused) {
  std::vector<double> step, rtdqt, surface;
  for (const FrameReport& r : fused.frames)
    if (!r.skipped) {
      step.push_back(r.rtdqt_seconds + r.fusion_seconds);
      rtdqt.push_back(r.rtdqt_seconds);
      surface.push_back(static_cast<double>(r.surface));
    }
  json frames = json::array();
  for (const FrameReport& r : fused.frames) frames.push_back(ToJson(r));
  json summary = {{"fusion", ToString(o.sequence.fusion)},
                  {"depth", o.depth.string()},
                  {"images", o.images.string()},
                  {"poses", o.poses},
                  {"reference_every", o.every},
                  {"posed_images", seq.images.size()},
                  {"totals", ToJson(fused.totals)},
                  {"fused", {{"vertices", fused.mesh.vertices.size()}, {"faces", fused.mesh.faces.size()},
                             {"area", fused.mesh.SurfaceArea()}}},
                  {"pixels_per_frame", fused.frames.empty() ? 0 : fused.frames[0].pixels},
                  {"median_triangles_per_frame", Median(surface)},
                  {"median_step_s", Median(step)},
                  {"median_rtdqt_s", Median(rtdqt)},
                  {"frames", frames}};
  if (!o.duplication.empty()) summary["duplicated_surface"] = DuplicationJson(fused, o.duplication);
  summary.update(VolumeJson(fused));
  return summary;
}

}  // namespace

json RunTessellateJob(const TessellateJobOptions& o, const fs::path& out) {
  o.sequence.Check();
  if (o.every < 1) throw InvalidArgument("--every must be >= 1");
  if (o.first < 0) throw InvalidArgument("--first must be >= 0");
  for (double t : o.duplication)
    if (!(t > 0)) throw InvalidArgument("--duplication: tolerances must be > 0");
  if (!fs::is_directory(o.depth)) throw IoError("--depth " + o.depth.string() + ": not a folder");
  if (!fs::is_directory(o.images)) throw IoError("--images " + o.images.string() + ": not a folder");
  const PosedSequence seq = LoadPosedSequence(o);
  const std::vector<int> reference = ReferenceFrames(o, seq);

  // LIFT's layers are consolidated and cleaned here, after the fusion
  // (FinishLift), so the fuser leaves its mesh as it is.
  const bool lift = o.sequence.fusion == FusionMode::kLift;
  SequenceOptions fusion = o.sequence;
  if (lift) fusion.clean = false;
  SequenceFuser fuser(fusion, seq.cameras);
  const io::PlyFormat format = o.ascii ? io::PlyFormat::kAscii : io::PlyFormat::kBinaryLittleEndian;
  Progress progress("tessellate", static_cast<std::int64_t>(reference.size()));
  for (int i : reference) {
    const ReferenceFrame frame = LoadReferenceFrame(o, seq, i);
    TriangleMesh frame_mesh;
    cv::Mat fate_image;
    const FrameReport r = fuser.AddFrame(frame, o.frame_meshes ? &frame_mesh : nullptr,
                                         o.fate_images ? &fate_image : nullptr);
    if (!fate_image.empty()) io::WriteImage(out / "frames" / (frame.name + ".fate.png"), fate_image);
    if (r.skipped) V2M_LOG_WARN("tessellate: the depth map of {} has no depth at all (skipped)", frame.name);
    else if (o.frame_meshes && !frame_mesh.empty()) io::WritePly(out / "frames" / (frame.name + ".ply"), frame_mesh, format);
    progress.Advance();
    ThrowIfInterrupted();  // core/interrupt.h: Ctrl-C stops between frames
  }
  progress.Finish();
  FusedModel fused = fuser.Finish();
  const json lift_steps = lift ? FinishLift(o, seq, &fused) : json::object();
  if (fused.mesh.empty()) throw GeometryError("tessellate: the fused mesh is empty (no frame had usable depth)");
  io::WritePly(out / "fused.ply", fused.mesh, format);
  json summary = SummaryJson(o, seq, fused);
  summary.update(lift_steps);
  WriteFileAtomically(out / "summary.json", [&](std::ostream& s) { s << summary.dump(2) << "\n"; }, false);
  return summary;
}

void PrintTessellateSummary(const json& s, std::FILE* to) {
  const json& t = s["totals"];
  auto n = [&](const json& j, const char* key) { return j[key].get<long long>(); };
  std::fprintf(to, "tessellate: %lld reference frames (%lld skipped), fusion %s\n", n(t, "frames"), n(t, "skipped"),
               s["fusion"].get<std::string>().c_str());
  std::fprintf(to, "  %-34s %lld (median %.0f per frame, %lld pixels per frame)\n", "triangles in (RTDQT surface)",
               n(t, "triangles_in"), s["median_triangles_per_frame"].get<double>(), n(s, "pixels_per_frame"));
  std::fprintf(to, "  %-34s %lld\n", "kept", n(t, "kept"));
  std::fprintf(to, "  %-34s %lld redundant, %lld occluded, %lld unreliable, %lld uncertain\n", "removed",
               n(t, "redundant"), n(t, "occluded"), n(t, "unreliable"), n(t, "uncertain"));
  if (n(t, "fused_vertices") || n(t, "collapsed_faces"))
    std::fprintf(to, "  %-34s %lld vertices fused, %lld faces collapsed\n", "vertex fusion", n(t, "fused_vertices"),
                 n(t, "collapsed_faces"));
  const json& f = s["fused"];
  std::fprintf(to, "  %-34s %lld vertices, %lld faces, area %.6g\n", "fused mesh", n(f, "vertices"), n(f, "faces"),
               f["area"].get<double>());
  std::fprintf(to, "  %-34s %.4f s (RTDQT %.4f s), total %.3f s + final pass %.3f s\n", "time per frame (median)",
               s["median_step_s"].get<double>(), s["median_rtdqt_s"].get<double>(),
               t["rtdqt_s"].get<double>() + t["fusion_s"].get<double>(), t["finish_s"].get<double>());
  if (s.contains("volume")) {
    const json& v = s["volume"];
    std::fprintf(to, "  %-34s voxel %.4g, truncation %.4g, %lld blocks (%.0f MB), %lld triangles\n", "volume",
                 v["voxel_size"].get<double>(), v["truncation"].get<double>(), n(v, "blocks"),
                 v["voxel_bytes"].get<double>() / 1e6, n(v, "triangles"));
  }
  if (s.contains("graph_cut")) {
    const json& g = s["graph_cut"];
    const json& sec = g["seconds"];
    std::fprintf(to, "  %-34s %lld samples -> %lld points (%lld used), %lld cells, %lld rays, %lld inside cells\n",
                 "graph cut", n(g, "samples"), n(g, "points"), n(g, "points_used"), n(g, "cells"), n(g, "rays"),
                 n(g, "inside_cells"));
    std::fprintf(to,
                 "  %-34s %lld cut facets: %lld back-facing, %lld long, %lld grazing and %lld misoriented dropped, "
                 "%lld faces\n",
                 "", n(g, "cut_facets"), n(g, "back_facets"), n(g, "long_facets"), n(g, "grazing_facets"),
                 n(g, "misoriented_facets"), n(g, "faces"));
    std::fprintf(to, "  %-34s points %.2f s, Delaunay %.2f s, rays %.2f s, max-flow %.2f s, extraction %.2f s\n", "",
                 sec["points"].get<double>(), sec["delaunay"].get<double>(), sec["rays"].get<double>(),
                 sec["max_flow"].get<double>(), sec["extract"].get<double>());
  }
  if (s.contains("cleanup")) {
    const json& c = s["cleanup"];
    std::fprintf(to, "  %-34s %lld -> %lld faces; %lld of %lld components removed (%.3g of the area); %lld holes filled\n",
                 "clean-up", n(c, "faces_in"), n(c, "faces_out"), n(c, "components_removed"), n(c, "components_in"),
                 c["area_in"].get<double>() > 0 ? c["area_removed"].get<double>() / c["area_in"].get<double>() : 0.0,
                 n(c, "holes_filled"));
  }
  if (s.contains("layer_consolidation")) {
    const json& l = s["layer_consolidation"];
    std::fprintf(to,
                 "  %-34s %lld -> %lld faces, area %.6g -> %.6g; new faces %lld dropped, %lld split; earlier faces "
                 "%lld replaced, %lld split (%.2f s)\n",
                 "layer consolidation", n(l, "faces_in"), n(l, "faces_out"), l["area_in"].get<double>(),
                 l["area_out"].get<double>(), n(l, "new_dropped"), n(l, "new_split"), n(l, "old_dropped"),
                 n(l, "old_split"), l["seconds"].get<double>());
  }
  if (s.contains("layer_components")) {
    const json& c = s["layer_components"];
    std::fprintf(to, "  %-34s %lld components across layers, %lld removed (%.3g of the area, %lld faces)\n",
                 "clean-up of the layers", n(c, "components_in"), n(c, "components_removed"),
                 c["area_in"].get<double>() > 0 ? c["area_removed"].get<double>() / c["area_in"].get<double>() : 0.0,
                 n(c, "faces_removed"));
  }
  for (const json& d : s.value("duplicated_surface_before_cleanup", json::array()))
    if (d.contains("fraction"))
      std::fprintf(to, "  %-34s by frame: %.4f of the area, mean layers %.3f\n",
                   fmt::format("before clean-up (tau {:.4g})", d["tolerance"].get<double>()).c_str(),
                   d["fraction"].get<double>(), d["mean_layers"].get<double>());
  for (const json& d : s.value("duplicated_surface", json::array())) {
    const std::string what = fmt::format("duplicated surface (tau {:.4g})", d["tolerance"].get<double>());
    if (d.contains("fraction"))
      std::fprintf(to, "  %-34s by frame: %.4f of the area (%lld of %lld samples), mean layers %.3f\n", what.c_str(),
                   d["fraction"].get<double>(), n(d, "duplicated"), n(d, "samples"), d["mean_layers"].get<double>());
    std::fprintf(to, "  %-34s by face: %.4f of the area, mean layers %.3f\n", what.c_str(),
                 d["fraction_by_face"].get<double>(), d["mean_layers_by_face"].get<double>());
  }
}

}  // namespace v2m::tessellate

#include "v2m/run/run_config.h"

#include "v2m/core/error.h"
#include "v2m/pipeline/frames_stage.h"
#include "v2m/sfm/sfm_job.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace v2m::run {
namespace {

using v2m::testing::ScratchDir;
using v2m::testing::WriteFileBytes;

// The default preset is the stages' own defaults, field for field — but
// for the depth stage's neighbours and label window, the tessellation, where
// the run fuses by the graph cut and cleans the mesh, and the face budget,
// which the texture stage's splits share with the decimation.
TEST(RunConfig, TheDefaultPresetIsTheStagesDefaults) {
  const nlohmann::json c = PresetConfig("default");
  const dense::DepthJobOptions d = DepthOptionsFromJson(c["depth"]), dd;
  EXPECT_EQ(d.multiview.method, dd.multiview.method);
  EXPECT_EQ(d.multiview.sweep.cost, dd.multiview.sweep.cost);
  // The run's choices, not the stage's (6 neighbours, no label window): half the depth time.
  EXPECT_EQ(d.multiview.subsequence.neighbours, 4);
  EXPECT_EQ(d.multiview.label_window, 8);
  EXPECT_EQ(dd.multiview.label_window, 0);
  EXPECT_EQ(d.multiview.sweep.sad_truncation, dd.multiview.sweep.sad_truncation);
  EXPECT_EQ(d.consistency, dd.consistency);
  EXPECT_EQ(ReferenceEvery(c["depth"]), 1);
  const tessellate::SequenceOptions t = TessellateOptionsFromJson(c["tessellate"]), td;
  EXPECT_EQ(t.fusion, tessellate::FusionMode::kGraphCut);  // the run's choice, not the stage's (LIFT)
  EXPECT_TRUE(t.clean);
  EXPECT_EQ(t.volume.voxel_px, td.volume.voxel_px);
  EXPECT_EQ(t.volume.min_weight, td.volume.min_weight);
  EXPECT_LT(t.cleanup.max_faces, 150000);
  EXPECT_EQ(t.rtdqt.q0, td.rtdqt.q0);
  EXPECT_EQ(t.lift.eps, td.lift.eps);
  const texture::TextureOptions x = TextureOptionsFromJson(c["texture"]), xd;
  EXPECT_EQ(x.selection.method, xd.selection.method);
  EXPECT_EQ(x.color.enabled, xd.color.enabled);
  EXPECT_EQ(x.untextured, xd.untextured);
  EXPECT_EQ(x.atlas.texel_scale, xd.atlas.texel_scale);
  EXPECT_EQ(x.visibility.fallback_min_cos, xd.visibility.fallback_min_cos);
  EXPECT_EQ(x.refine.max_faces, 150000);
  nlohmann::json s = c["texture"];
  s["fallback_min_cos"] = 0.3;  // >= min_cos: the fallback off
  EXPECT_EQ(TextureOptionsFromJson(s).visibility.fallback_min_cos, 0.3);
  s["fallback_min_cos"] = 1.5;
  EXPECT_THROW(TextureOptionsFromJson(s), InvalidArgument);
  EXPECT_EQ(c["keyframes"], pipeline::ToJson(pipeline::KeyframeOptions{}));
}

TEST(RunConfig, PresetsChangeWhatTheySay) {
  const nlohmann::json fast = PresetConfig("fast"), quality = PresetConfig("quality");
  EXPECT_EQ(ReferenceEvery(fast["depth"]), 2);
  EXPECT_EQ(DepthOptionsFromJson(fast["depth"]).multiview.subsequence.neighbours, 4);
  EXPECT_EQ(TextureOptionsFromJson(fast["texture"]).selection.method, texture::ViewSelectionMethod::kBest);
  EXPECT_EQ(TessellateOptionsFromJson(fast["tessellate"]).fusion, tessellate::FusionMode::kVolume);
  EXPECT_EQ(DepthOptionsFromJson(quality["depth"]).multiview.sweep.cost, dense::SweepCost::kCensus);
  EXPECT_EQ(DepthOptionsFromJson(quality["depth"]).consistency, dense::ConsistencyMode::kFilter);
  EXPECT_EQ(quality["texture"], PresetConfig("default")["texture"]);
  EXPECT_THROW(PresetConfig("best"), InvalidArgument);
}

TEST(RunConfig, TheVolumeAndCleanUpFieldsReachTheTessellation) {
  ScratchDir dir;
  WriteFileBytes(dir / "v.json", R"({"tessellate": {"fusion": "lift", "clean": false, "voxel_px": 2.5,
      "min_weight": 3, "carve": false, "max_faces": 1000, "max_error": 0.1}})");
  const tessellate::SequenceOptions t = TessellateOptionsFromJson(LoadRunConfig("default", dir / "v.json")["tessellate"]);
  EXPECT_EQ(t.fusion, tessellate::FusionMode::kLift);
  EXPECT_FALSE(t.clean);
  EXPECT_EQ(t.volume.voxel_px, 2.5);
  EXPECT_EQ(t.volume.min_weight, 3);
  EXPECT_FALSE(t.volume.carve);
  EXPECT_EQ(t.cleanup.max_faces, 1000);
  EXPECT_EQ(t.cleanup.max_error, 0.1);
  WriteFileBytes(dir / "bad.json", R"({"tessellate": {"voxel_px": -1}})");
  EXPECT_THROW(LoadRunConfig("default", dir / "bad.json"), InvalidArgument);
}

TEST(RunConfig, TheGraphCutFilterFieldsReachTheTessellation) {
  ScratchDir dir;
  WriteFileBytes(dir / "g.json", R"({"tessellate": {"fusion": "graphcut", "gc_min_view_cos": 0.3,
      "gc_grazing_edge_px": 7, "gc_border_px": 2}})");
  const tessellate::SequenceOptions t = TessellateOptionsFromJson(LoadRunConfig("default", dir / "g.json")["tessellate"]);
  EXPECT_EQ(t.fusion, tessellate::FusionMode::kGraphCut);
  EXPECT_EQ(t.graph_cut.min_view_cos, 0.3);
  EXPECT_EQ(t.graph_cut.grazing_edge_px, 7);
  EXPECT_EQ(t.graph_cut.border_px, 2);
  WriteFileBytes(dir / "bad.json", R"({"tessellate": {"gc_min_view_cos": 1.5}})");
  EXPECT_THROW(LoadRunConfig("default", dir / "bad.json"), InvalidArgument);
}

TEST(RunConfig, ThePlaneFillFieldsReachTheDepthJob) {
  const dense::DepthJobOptions d = DepthOptionsFromJson(PresetConfig("default")["depth"]), dd;
  EXPECT_TRUE(d.plane_fill);  // the run's choice; `video2mesh depth` keeps it off
  EXPECT_FALSE(dd.plane_fill);
  EXPECT_EQ(d.plane_fill_options.min_share, dd.plane_fill_options.min_share);
  ScratchDir dir;
  WriteFileBytes(dir / "p.json", R"({"depth": {"plane_fill": true, "plane_fill_k": 500, "plane_fill_confirmations": 3,
      "plane_fill_min_share": 0.4, "plane_fill_planes": 2, "plane_fill_keep_off_plane": true, "plane_fill_check": false}})");
  const dense::DepthJobOptions p = DepthOptionsFromJson(LoadRunConfig("default", dir / "p.json")["depth"]);
  EXPECT_TRUE(p.plane_fill);
  EXPECT_EQ(p.plane_fill_options.segment_k, 500);
  EXPECT_EQ(p.plane_fill_options.min_confirmations, 3);
  EXPECT_EQ(p.plane_fill_options.min_share, 0.4);
  EXPECT_EQ(p.plane_fill_options.max_planes, 2);
  EXPECT_TRUE(p.plane_fill_options.keep_off_plane);
  EXPECT_FALSE(p.plane_fill_check);
  WriteFileBytes(dir / "bad.json", R"({"depth": {"plane_fill_min_share": 0}})");
  EXPECT_THROW(LoadRunConfig("default", dir / "bad.json"), InvalidArgument);
}

// Without poses: what self-calibration refines, the focal guess, the budget.
TEST(RunConfig, TheSfmSectionReachesStructureFromMotion) {
  const auto held = [](const sfm::SfmJobOptions& o, const char* name) {
    const auto& c = o.global.constant_intrinsics;
    return std::find(c.begin(), c.end(), name) != c.end();
  };
  const sfm::SfmJobOptions d = SfmOptionsFromJson(PresetConfig("default")["sfm"]);
  EXPECT_TRUE(d.global.refine_intrinsics);
  EXPECT_FALSE(d.focal_px.has_value());
  EXPECT_EQ(d.global.feature_budget, 500);
  for (const char* name : {"cx", "cy", "k1", "k2"}) EXPECT_TRUE(held(d, name)) << name;
  EXPECT_FALSE(held(d, "f"));
  ScratchDir dir;
  WriteFileBytes(dir / "s.json", R"({"sfm": {"focal_px": 900.0, "refine_distortion": true, "feature_budget": 0,
      "seed": 7}})");
  const sfm::SfmJobOptions o = SfmOptionsFromJson(LoadRunConfig("default", dir / "s.json")["sfm"]);
  EXPECT_EQ(o.focal_px.value_or(0), 900);
  EXPECT_FALSE(held(o, "k1"));
  EXPECT_TRUE(held(o, "cx"));
  EXPECT_EQ(o.global.feature_budget, 0);
  EXPECT_EQ(o.local.seed, 7u);
  EXPECT_EQ(o.global.seed, 7u);
  WriteFileBytes(dir / "bad.json", R"({"sfm": {"focal_px": -1.0}})");
  try {
    LoadRunConfig("default", dir / "bad.json");
    ADD_FAILURE() << "a negative focal length was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("sfm.focal_px"), std::string::npos) << e.what();
  }
}

TEST(RunConfig, AConfigFileOverridesFieldsAndIsValidatedNamingTheField) {
  ScratchDir dir;
  WriteFileBytes(dir / "ok.json", R"({"depth": {"cost": "census", "every": 3}, "texture": {"color_adjust": false}})");
  const nlohmann::json c = LoadRunConfig("default", dir / "ok.json");
  EXPECT_EQ(c["depth"]["cost"], "census");
  EXPECT_EQ(ReferenceEvery(c["depth"]), 3);
  EXPECT_FALSE(TextureOptionsFromJson(c["texture"]).color.enabled);
  EXPECT_EQ(c["tessellate"], PresetConfig("default")["tessellate"]);  // untouched sections stay

  const auto message = [&](const std::string& text) {
    WriteFileBytes(dir / "bad.json", text);
    try {
      LoadRunConfig("default", dir / "bad.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string bad = (dir / "bad.json").string();
  EXPECT_EQ(message(R"({"depth": {"neighbors": 3}})"), bad + ": depth.neighbors: unknown field");
  EXPECT_EQ(message(R"({"dense": {}})").find(bad + ": unknown section 'dense'"), 0u);
  EXPECT_EQ(message(R"({"depth": {"neighbours": 2.5}})"), bad + ": depth.neighbours: must be an integer");
  EXPECT_EQ(message(R"({"texture": {"color_adjust": "yes"}})"), bad + ": texture.color_adjust: must be true or false");
  EXPECT_EQ(message(R"({"depth": {"cost": "ssd"}})").find(bad + ": "), 0u);  // the parser's message, named
  EXPECT_EQ(message(R"({"depth": {"every": 0}})"), bad + ": depth.every must be >= 1");
  EXPECT_NE(message("{ not json").find(bad + ": not valid JSON"), std::string::npos);
  EXPECT_THROW(LoadRunConfig("default", dir / "missing.json"), IoError);
}

}  // namespace
}  // namespace v2m::run

// v2m_report_workspace: `video2mesh run` with the report, until the CLI has
// --gt: the same StageRunner and stages as apps/video2mesh/cmd_run.cc
// (frames, sparse, depth, tessellate, model of the preset) followed by the
// report stage against the dataset's ground truth, on a `video2mesh synth`
// dataset (its images and COLMAP poses):
//
//   v2m_report_workspace WORK GT [PRESET]      (PRESET: fast, default, quality)
#include "v2m/core/error.h"
#include "v2m/io/pose_source.h"
#include "v2m/pipeline/frames_stage.h"
#include "v2m/pipeline/sparse_stage.h"
#include "v2m/pipeline/stage_runner.h"
#include "v2m/report/report_stage.h"
#include "v2m/run/reconstruction_stages.h"
#include "v2m/run/run_config.h"

#include <cstdio>
#include <exception>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

int Run(const fs::path& work, const fs::path& gt, const std::string& preset) {
  const json config = v2m::run::LoadRunConfig(preset, {});
  const fs::path images = fs::absolute(gt / "images");
  const std::string poses = "colmap:" + fs::absolute(gt / "sparse").string();
  v2m::pipeline::StageRunner runner(v2m::pipeline::Workspace::Open(work), {{"images", images.string()}, {"poses", poses}},
                                    {{"preset", preset}, {"config", config}});
  runner.Add(v2m::pipeline::MakeFramesStage({images, {}, {}}, v2m::pipeline::KeyframeOptionsFromJson(config["keyframes"])));
  runner.Add(v2m::pipeline::MakeSparseStage(v2m::io::PoseSource::Parse(poses), images));
  runner.Add(v2m::run::MakeDepthStage(config["depth"]));
  runner.Add(v2m::run::MakeTessellateStage(config["tessellate"], config["depth"]));
  runner.Add(v2m::run::MakeModelStage(config["texture"]));
  v2m::report::ReportOptions options;
  options.gt = gt;
  runner.Add(v2m::report::MakeReportStage(options));
  runner.Run();
  std::printf("%s\n", (work / "report" / "report.html").string().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr, "usage: %s WORK GT [PRESET]\n", argv[0]);
    return 2;
  }
  try {
    return Run(argv[1], argv[2], argc == 4 ? argv[3] : "default");
  } catch (const v2m::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
}

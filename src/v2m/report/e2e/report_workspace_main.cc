// v2m_report_workspace: a real workspace for the report's end-to-end and
// browser tests, until `video2mesh run` runs the depth, tessellate and model
// stages itself. A StageRunner runs stages named like the run's that copy the
// outputs of the `video2mesh depth`, `tessellate` and `texture` commands into
// the workspace layout (docs/pipeline.md), then the report stage:
//
//   v2m_report_workspace WORK GT DEPTH_OUT TESSELLATE_OUT TEXTURE_OUT
//
// DEPTH_OUT holds depth/ (+ preview/) and depth.json as `video2mesh depth`
// writes them; GT is the `video2mesh synth` dataset.
#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/pipeline/stage_runner.h"
#include "v2m/report/report_stage.h"

#include <cstdio>
#include <exception>

namespace {

namespace fs = std::filesystem;

void CopyFiles(const fs::path& from, const fs::path& to, const std::string& suffix = "") {
  if (!fs::is_directory(from)) throw v2m::IoError(from.string() + ": not a folder");
  for (const auto& entry : fs::directory_iterator(from))
    if (entry.is_regular_file() && entry.path().string().ends_with(suffix))
      fs::copy_file(entry.path(), to / entry.path().filename(), fs::copy_options::overwrite_existing);
}

int Run(const fs::path& work, const fs::path& gt, const fs::path& depth, const fs::path& tessellate,
        const fs::path& texture) {
  v2m::pipeline::StageRunner runner(v2m::pipeline::Workspace::Open(work),
                                    {{"images", fs::absolute(gt / "images").string()},
                                     {"poses", "colmap:" + fs::absolute(gt / "sparse").string()}},
                                    {{"fixture", "v2m_report_workspace"}});
  runner.Add({"depth", {depth}, {}, {}, [&](const v2m::pipeline::StageContext& c) {
                CopyFiles(depth / "depth", c.output_dir);
                if (fs::is_directory(depth / "preview")) CopyFiles(depth / "preview", c.output_dir, ".png");
                fs::copy_file(depth / "depth.json", c.output_dir / "depth.json");
              }});
  runner.Add({"tessellate", {tessellate}, {"depth"}, {}, [&](const v2m::pipeline::StageContext& c) {
                CopyFiles(tessellate, c.output_dir);
              }});
  runner.Add({"model", {texture}, {"tessellate"}, {}, [&](const v2m::pipeline::StageContext& c) {
                CopyFiles(texture, c.output_dir);
              }});
  v2m::report::ReportOptions options;
  options.gt = gt;
  runner.Add(v2m::report::MakeReportStage(options));
  runner.Run();
  std::printf("%s\n", (work / "report" / "report.html").string().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: %s WORK GT DEPTH_OUT TESSELLATE_OUT TEXTURE_OUT\n", argv[0]);
    return 2;
  }
  try {
    return Run(argv[1], argv[2], argv[3], argv[4], argv[5]);
  } catch (const v2m::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
}

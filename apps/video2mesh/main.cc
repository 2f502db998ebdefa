// video2mesh: frames and poses in, textured 3D model out. This file holds
// the global options and the mapping of failures onto exit statuses:
//   0 success, 2 bad input (v2m::Error, a command-line error), 130 / 143
//   interrupted by SIGINT / SIGTERM (core/interrupt.h; `run` resumes),
//   1 internal failure (anything else).
#include "commands.h"

#include "v2m/core/error.h"
#include "v2m/core/interrupt.h"
#include "v2m/core/logging.h"
#include "v2m/core/parallel.h"
#include "v2m/core/progress.h"

#include <cstdio>
#include <map>

int main(int argc, char** argv) {
  CLI::App app{"video2mesh " V2M_VERSION
               " — dense, textured 3D models from video or image sequences, on the CPU"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "video2mesh " V2M_VERSION);
  int threads = 0;
  std::string log_level = "info", progress = "auto";
  app.add_option("--threads", threads, "Worker threads (0 = all cores)")->capture_default_str();
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")->capture_default_str();
  app.add_option("--progress", progress, "auto (bar on a terminal), bar, json (one object per line), none")
      ->capture_default_str();

  std::map<CLI::App*, v2m::cli::Command> commands;
  auto add = [&](const char* name, const char* help, auto reg) {
    CLI::App* sub = app.add_subcommand(name, help);
    commands[sub] = reg(*sub);
  };
  add("info", "Describe a sparse model, depth map, point cloud, mesh, image folder or video",
      v2m::cli::RegisterInfo);
  add("convert", "Convert poses between COLMAP, projection matrices and Middlebury par; PLY ascii <-> binary",
      v2m::cli::RegisterConvert);
  add("synth", "Render a synthetic dataset with exact ground truth (urban, house, facade, interior)", v2m::cli::RegisterSynth);
  add("eval", "Compare depth maps, a mesh or point cloud, poses or a disparity map with ground truth",
      v2m::cli::RegisterEval);
  add("stereo", "Disparity map of a rectified image pair (SGM 8/16 paths, DP or local; census, SAD or NCC)",
      v2m::cli::RegisterStereo);
  add("texture", "Texture a mesh from posed images; export OBJ+MTL+PNG, binary glTF and a coloured PLY",
      v2m::cli::RegisterTexture);
  add("tessellate", "Mesh depth maps (RTDQT) and fuse them (LIFT or view-centred filtering)", v2m::cli::RegisterTessellate);
  add("sfm", "Structure from motion: cameras, poses and sparse points of an image sequence (COLMAP model)",
      v2m::cli::RegisterSfm);
  add("depth", "Multi-view depth maps of reference frames (plane sweep, triangulation prior, SGM)",
      v2m::cli::RegisterDepth);
  add("run", "Frames + poses to a textured model, in a resumable workspace",
      v2m::cli::RegisterRun);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help, version or the parse error
    return code == 0 ? 0 : 2;
  }

  try {
    v2m::SetLogLevel(log_level);
    v2m::SetProgressMode(v2m::ParseProgressMode(progress));
    v2m::SetThreadCount(threads);
    for (auto& [sub, run] : commands)
      if (sub->parsed()) run();
    return 0;
  } catch (const v2m::Interrupted& e) {
    std::fprintf(stderr, "stopped: %s\n", e.what());
    return 128 + e.signal();  // as the shell reports a process killed by that signal
  } catch (const v2m::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
}

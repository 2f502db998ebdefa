// The subcommands of the video2mesh CLI. Each Register* adds its options to
// `app` and returns the function that runs it after parsing. A command
// reports bad input by throwing v2m::Error (exit status 2).
#pragma once

#include "v2m/sfm/sfm_job.h"

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace v2m::cli {

using Command = std::function<void()>;

Command RegisterInfo(CLI::App& app);
Command RegisterConvert(CLI::App& app);
Command RegisterSynth(CLI::App& app);
Command RegisterEval(CLI::App& app);
Command RegisterStereo(CLI::App& app);
Command RegisterTexture(CLI::App& app);
Command RegisterTessellate(CLI::App& app);
Command RegisterDepth(CLI::App& app);
Command RegisterRun(CLI::App& app);
Command RegisterSfm(CLI::App& app);

// --known-distance FRAME FRAME D of `command` (run, sfm), checked; the frames
// are looked up among the frames when structure from motion runs.
sfm::SfmJobOptions::KnownDistance ParseKnownDistance(const std::vector<std::string>& words, const std::string& command);

}  // namespace v2m::cli

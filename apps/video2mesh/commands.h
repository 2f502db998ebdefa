// The subcommands of the video2mesh CLI. Each Register* adds its options to
// `app` and returns the function that runs it after parsing. A command
// reports bad input by throwing v2m::Error (exit status 2).
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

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

}  // namespace v2m::cli

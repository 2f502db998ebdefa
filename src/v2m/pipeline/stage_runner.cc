#include "v2m/pipeline/stage_runner.h"

#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/core/progress.h"
#include "v2m/pipeline/hash.h"
#include "v2m/pipeline/peak_memory.h"

#include <algorithm>
#include <chrono>
#include <ctime>

namespace v2m::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string UtcNow() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

// Every regular file under `folder`, relative to `root`, sorted, with its hash.
std::vector<OutputRecord> HashOutputs(const fs::path& root, const fs::path& folder) {
  std::vector<OutputRecord> outputs;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    outputs.push_back({fs::relative(entry.path(), root).generic_string(), HashPath(entry.path())});
  }
  std::sort(outputs.begin(), outputs.end(),
            [](const OutputRecord& a, const OutputRecord& b) { return a.path < b.path; });
  return outputs;
}

void ReplaceFolder(const fs::path& temporary, const fs::path& final_folder) {
  // A crash between the two steps leaves no folder and a record that is not
  // complete, so the next run redoes the stage: never a mix of old and new.
  std::error_code ec;
  fs::remove_all(final_folder, ec);
  if (ec) throw IoError(final_folder.string() + ": cannot remove the previous output: " + ec.message());
  fs::rename(temporary, final_folder, ec);
  if (ec) throw IoError(final_folder.string() + ": cannot rename the completed stage folder into place: " + ec.message());
}

}  // namespace

std::vector<fs::path> StageContext::OutputsOf(const std::string& stage) const {
  const StageRecord* record = manifest.Find(stage);
  if (record == nullptr || record->status != StageStatus::kComplete) {
    throw Error(workspace.manifest_path().string() + ": stage '" + stage + "' has not completed");
  }
  std::vector<fs::path> paths;
  for (const OutputRecord& o : record->outputs) paths.push_back(workspace.root() / o.path);
  return paths;
}

StageRunner::StageRunner(Workspace workspace, json inputs, json options)
    : workspace_(std::move(workspace)), inputs_(std::move(inputs)), options_(std::move(options)) {}

void StageRunner::Add(Stage stage) {
  workspace_.folder(stage.name);  // InvalidArgument for an unknown folder
  if (!stage.run) throw InvalidArgument("stage '" + stage.name + "' has no run function");
  for (const Stage& s : stages_) {
    if (s.name == stage.name) throw InvalidArgument("stage '" + stage.name + "' added twice");
  }
  for (const std::string& read : stage.reads) {
    if (std::none_of(stages_.begin(), stages_.end(), [&](const Stage& s) { return s.name == read; })) {
      throw InvalidArgument("stage '" + stage.name + "' reads '" + read +
                            "', which is not an earlier stage");
    }
  }
  stages_.push_back(std::move(stage));
}

std::size_t StageRunner::IndexOf(const std::string& name, const char* flag) const {
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    if (stages_[i].name == name) return i;
  }
  std::string names;
  for (const Stage& s : stages_) names += (names.empty() ? "" : ", ") + s.name;
  throw InvalidArgument(std::string(flag) + " " + name + ": no such stage (stages: " + names + ")");
}

std::uint64_t StageRunner::InputHash(const Stage& stage, const Manifest& manifest) const {
  Hasher hasher;
  for (const fs::path& path : stage.input_paths) hasher.UpdateU64(HashPath(path));
  for (const std::string& read : stage.reads) {
    const StageRecord* record = manifest.Find(read);
    if (record == nullptr || record->status != StageStatus::kComplete) {
      throw Error(workspace_.manifest_path().string() + ": stage '" + stage.name + "' needs '" +
                  read + "', which has not completed");
    }
    hasher.UpdateField(read);
    for (const OutputRecord& o : record->outputs) hasher.UpdateField(o.path).UpdateU64(o.hash);
  }
  return hasher.digest();
}

std::string StageRunner::WhyNotUpToDate(const Stage& stage, const Manifest& manifest) const {
  const StageRecord* record = manifest.Find(stage.name);
  if (record == nullptr) return "never ran";
  if (record->status != StageStatus::kComplete) return "last run " + ToString(record->status);
  if (record->options_hash != HashJson(stage.options)) return "options changed";
  if (record->input_hash != InputHash(stage, manifest)) return "inputs changed";
  for (const OutputRecord& o : record->outputs) {
    const fs::path path = workspace_.root() / o.path;
    if (!fs::is_regular_file(path)) return "output " + o.path + " is missing";
    if (HashPath(path) != o.hash) return "output " + o.path + " was modified";
  }
  return "";
}

void StageRunner::RunOne(const Stage& stage, Manifest& manifest) const {
  StageRecord& record = manifest.FindOrAdd(stage.name);
  record = StageRecord{};
  record.name = stage.name;
  record.status = StageStatus::kRunning;
  record.input_hash = InputHash(stage, manifest);
  record.options = stage.options;
  record.options_hash = HashJson(stage.options);
  record.started = UtcNow();
  WriteManifest(workspace_.manifest_path(), manifest);

  const fs::path temporary = workspace_.temporary_folder(stage.name);
  std::error_code ec;
  fs::remove_all(temporary, ec);
  fs::create_directories(temporary, ec);
  if (ec) throw IoError(temporary.string() + ": cannot create the stage folder: " + ec.message());

  const PeakMemoryMeter meter;
  const auto start = std::chrono::steady_clock::now();
  auto finish = [&](StageStatus status) {
    const PeakMemory peak = meter.Read();
    StageRecord& r = manifest.FindOrAdd(stage.name);
    r.status = status;
    r.finished = UtcNow();
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.peak_rss_mb = peak.mb;
    r.peak_rss_scope = peak.scope;
  };
  try {
    const StageContext context{workspace_, manifest, stage.options, temporary};
    stage.run(context);
    ReplaceFolder(temporary, workspace_.folder(stage.name));
    manifest.FindOrAdd(stage.name).outputs =
        HashOutputs(workspace_.root(), workspace_.folder(stage.name));
    finish(StageStatus::kComplete);
  } catch (const std::exception& e) {
    fs::remove_all(temporary, ec);
    finish(StageStatus::kFailed);
    manifest.FindOrAdd(stage.name).error = e.what();
    WriteManifest(workspace_.manifest_path(), manifest);
    throw;
  }
  WriteManifest(workspace_.manifest_path(), manifest);
}

std::vector<StageOutcome> StageRunner::Run(const RunOptions& options) {
  if (stages_.empty()) return {};
  const std::size_t first = options.from.empty() ? 0 : IndexOf(options.from, "--from");
  const std::size_t last = options.until.empty() ? stages_.size() - 1 : IndexOf(options.until, "--until");
  if (first > last) {
    throw InvalidArgument("--from " + stages_[first].name + " comes after --until " + stages_[last].name);
  }

  Manifest manifest = ReadManifest(workspace_.manifest_path());
  const bool fresh = manifest.inputs.empty() && manifest.stages.empty();
  if (!fresh && manifest.inputs != inputs_) {
    if (!options.force) {
      throw Error(workspace_.manifest_path().string() +
                  ": this workspace holds another run (different inputs); use a new folder or --force");
    }
    manifest.stages.clear();
  }
  manifest.inputs = inputs_;
  manifest.options = options_;
  WriteManifest(workspace_.manifest_path(), manifest);

  std::vector<StageOutcome> outcomes;
  Progress progress("pipeline", static_cast<std::int64_t>(last - first + 1));
  bool rerun_rest = false;
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    const Stage& stage = stages_[i];
    StageOutcome outcome{stage.name, StageAction::kNotSelected, ""};
    if (i < first) {
      const std::string why = WhyNotUpToDate(stage, manifest);
      if (!why.empty()) {
        throw Error("--from " + stages_[first].name + ": the earlier stage '" + stage.name +
                    "' is not up to date (" + why + "); run it first");
      }
      outcome.reason = "before --from";
    } else if (i > last) {
      outcome.reason = "after --until";
    } else {
      std::string why = rerun_rest ? "an earlier stage ran"
                        : (i == first && !options.from.empty()) ? "--from"
                                                                : WhyNotUpToDate(stage, manifest);
      if (why.empty()) {
        outcome = {stage.name, StageAction::kSkipped, "up to date"};
        V2M_LOG_INFO("stage {}/{} {}: up to date, skipped", i + 1, stages_.size(), stage.name);
      } else {
        V2M_LOG_INFO("stage {}/{} {}: running ({})", i + 1, stages_.size(), stage.name, why);
        SetProgressContext(std::to_string(i + 1) + "/" + std::to_string(stages_.size()) + " " + stage.name);
        try {
          RunOne(stage, manifest);
        } catch (...) {
          SetProgressContext("");
          throw;
        }
        SetProgressContext("");
        rerun_rest = true;
        outcome = {stage.name, StageAction::kRan, why};
      }
      progress.Advance();
    }
    outcomes.push_back(outcome);
  }
  progress.Finish();
  return outcomes;
}

}  // namespace v2m::pipeline

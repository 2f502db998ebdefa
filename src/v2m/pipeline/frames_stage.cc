#include "v2m/pipeline/frames_stage.h"

#include "v2m/core/atomic_file.h"
#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/core/parallel.h"
#include "v2m/core/progress.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <set>

namespace v2m::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

json ToJson(const KeyframeOptions& o) {
  return {{"blur_ratio", o.blur_ratio},
          {"min_parallax_px", o.min_parallax_px},
          {"max_analysis_width", o.max_analysis_width},
          {"max_corners", o.max_corners},
          {"corner_quality", o.corner_quality},
          {"min_corner_distance_px", o.min_corner_distance_px},
          {"min_tracked", o.min_tracked},
          {"min_tracked_fraction", o.min_tracked_fraction},
          {"max_forward_backward_px", o.max_forward_backward_px},
          {"max_parallax_fraction", o.max_parallax_fraction}};
}

KeyframeOptions KeyframeOptionsFromJson(const json& j) {
  KeyframeOptions o;
  const json defaults = ToJson(o);
  if (!j.is_object()) throw InvalidArgument("keyframe options: expected a JSON object");
  for (const auto& [key, value] : j.items()) {
    if (!defaults.contains(key)) throw InvalidArgument("keyframe options: unknown field '" + key + "'");
    if (!value.is_number() || (defaults[key].is_number_integer() && !value.is_number_integer())) {
      throw InvalidArgument("keyframe options: '" + key + "' must be a" +
                            (defaults[key].is_number_integer() ? "n integer" : " number"));
    }
  }
  json merged = defaults;
  merged.update(j);
  o.blur_ratio = merged["blur_ratio"];
  o.min_parallax_px = merged["min_parallax_px"];
  o.max_analysis_width = merged["max_analysis_width"];
  o.max_corners = merged["max_corners"];
  o.corner_quality = merged["corner_quality"];
  o.min_corner_distance_px = merged["min_corner_distance_px"];
  o.min_tracked = merged["min_tracked"];
  o.min_tracked_fraction = merged["min_tracked_fraction"];
  o.max_forward_backward_px = merged["max_forward_backward_px"];
  o.max_parallax_fraction = merged["max_parallax_fraction"];
  o.Check();
  return o;
}

namespace {

// Writes the kept keyframes: the j-th (0-based, in order) goes to holdout/
// when j % every == every − 1, the others next to keyframes.json.
class KeyframeWriter {
 public:
  KeyframeWriter(fs::path out, int holdout_every) : out_(std::move(out)), every_(holdout_every) {}

  // The output name relative to the stage folder.
  std::string Write(const std::string& name, const cv::Mat& image) {
    const bool held = every_ > 0 && kept_ % every_ == every_ - 1;
    ++kept_;
    const std::string output = held ? kHoldoutFolder + ("/" + name) : name;
    io::WriteImage(out_ / output, image);
    return output;
  }

 private:
  fs::path out_;
  int every_ = 0, kept_ = 0;
};

json DecisionToJson(const KeyframeDecision& d, const std::string& source, const std::string& output) {
  return {{"index", d.index},
          {"source", source},
          {"output", output},
          {"held_out", output.starts_with(std::string(kHoldoutFolder) + "/")},
          {"sharpness", d.sharpness},
          {"parallax_px", std::isnan(d.parallax_px) ? json(nullptr) : json(d.parallax_px)},
          {"tracked", d.tracked},
          {"kept", d.kept},
          {"reason", d.reason}};
}

// Warns about the keyframes after a jump the matching may not bridge.
void WarnAboutLargeParallax(const json& decisions) {
  std::vector<std::string> after_jump;
  for (const json& d : decisions)
    if (d["reason"] == "large parallax" || d["reason"] == "lost track") after_jump.push_back(d["source"]);
  if (after_jump.empty()) return;
  V2M_LOG_WARN("frames: {} of {} frames moved too much since the previous keyframe (large parallax or lost "
               "track), first {}: matching may fail there; a denser sequence helps (frames/keyframes.json)",
               after_jump.size(), decisions.size(), after_jump.front());
}

void WriteDecisions(const fs::path& path, const json& decisions) {
  WarnAboutLargeParallax(decisions);
  const std::string text = json{{"frames", decisions}}.dump(2) + "\n";
  WriteFileAtomically(path, [&](std::ostream& out) { out << text; }, /*binary=*/false);
}

// The frames of one sequence share one camera: a differing size is an error
// naming the first such file, its size and the first frame's.
void CheckOneSize(const std::vector<fs::path>& images, const std::vector<cv::Size>& sizes) {
  for (std::size_t i = 1; i < images.size(); ++i) {
    if (sizes[i] == sizes[0]) continue;
    throw InvalidArgument(images[i].string() + " is " + SizeText(sizes[i].width, sizes[i].height) + ", but " +
                          images[0].filename().string() + " (the first frame) is " +
                          SizeText(sizes[0].width, sizes[0].height) +
                          ": the frames of a sequence must have one size");
  }
}

void SelectFromImages(const fs::path& dir, const KeyframeOptions& options, int holdout_every, const fs::path& out) {
  const std::vector<fs::path> images = io::ListImages(dir);
  std::set<std::string> stems;
  for (const fs::path& p : images) {
    if (!stems.insert(p.stem().string()).second) {
      throw InvalidArgument(p.string() + ": another image in " + dir.string() +
                            " has the same name stem; frames are written as <stem>.png");
    }
  }
  std::vector<double> sharpness(images.size());
  std::vector<cv::Size> sizes(images.size());
  {
    Progress progress("frames: sharpness", static_cast<std::int64_t>(images.size()));
    ParallelFor(0, static_cast<std::int64_t>(images.size()), [&](std::int64_t b, std::int64_t e) {
      for (std::int64_t i = b; i < e; ++i) {
        const cv::Mat image = io::ReadImage(images[i]);
        sizes[i] = image.size();
        sharpness[i] = Sharpness(image, options);
        progress.Advance();
      }
    });
  }
  CheckOneSize(images, sizes);
  KeyframeSelector selector(options, Median(sharpness));
  KeyframeWriter writer(out, holdout_every);
  json decisions = json::array();
  Progress progress("frames: keyframes", static_cast<std::int64_t>(images.size()));
  for (std::size_t i = 0; i < images.size(); ++i) {
    const cv::Mat image = io::ReadImage(images[i]);
    const KeyframeDecision d = selector.Offer(static_cast<int>(i), image, sharpness[i]);
    const std::string output = d.kept ? writer.Write(images[i].stem().string() + ".png", image) : "";
    decisions.push_back(DecisionToJson(d, images[i].filename().string(), output));
    progress.Advance();
  }
  WriteDecisions(out / "keyframes.json", decisions);
}

std::string VideoFrameName(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06d.png", index);
  return name;
}

void SelectFromVideo(const FramesInput& input, const KeyframeOptions& options, int holdout_every, const fs::path& out) {
  input.selection.Check();
  std::vector<double> sharpness;
  std::vector<int> indices;
  io::DecodeVideo(input.video, input.selection, [&](int index, const cv::Mat& frame) {
    indices.push_back(index);
    sharpness.push_back(Sharpness(frame, options));
  });
  KeyframeSelector selector(options, Median(sharpness));
  KeyframeWriter writer(out, holdout_every);
  json decisions = json::array();
  std::size_t n = 0;
  Progress progress("frames: keyframes", static_cast<std::int64_t>(indices.size()));
  io::DecodeVideo(input.video, input.selection, [&](int index, const cv::Mat& frame) {
    if (n >= indices.size() || indices[n] != index) {
      throw FormatError(input.video.string() + ": decoding again gave other frames (frame " +
                        std::to_string(index) + ")");
    }
    const KeyframeDecision d = selector.Offer(index, frame, sharpness[n++]);
    const std::string output = d.kept ? writer.Write(VideoFrameName(index), frame) : "";
    decisions.push_back(DecisionToJson(d, "frame " + std::to_string(index), output));
    progress.Advance();
  });
  if (n != indices.size()) {
    throw FormatError(input.video.string() + ": decoding again gave fewer frames");
  }
  WriteDecisions(out / "keyframes.json", decisions);
}

}  // namespace

long long FrameNumberInName(const std::string& name) {
  const std::string stem = fs::path(name).stem().string();
  const std::size_t end = stem.find_last_of("0123456789");
  if (end == std::string::npos) return -1;
  std::size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
  if (end - begin + 1 > 18) return -1;  // not a frame number (and beyond long long)
  return std::stoll(stem.substr(begin, end - begin + 1));
}

std::string FindFrameByName(const std::string& name, const std::vector<fs::path>& frames, const std::string& what,
                            const std::string& noun) {
  // All digits: a frame number (FrameNumberInName refuses one too long to be one).
  const long long number =
      !name.empty() && name.find_first_not_of("0123456789") == std::string::npos ? FrameNumberInName(name) : -1;
  for (const auto& f : frames) {
    const std::string file = f.filename().string();
    if (file == name || f.stem().string() == name || (number >= 0 && FrameNumberInName(file) == number)) return file;
  }
  if (frames.empty()) throw InvalidArgument(what + ": " + name + " is not one of the " + noun + " (there are none)");
  throw InvalidArgument(what + ": " + name + " is not one of the " + std::to_string(frames.size()) + " " + noun + " (" +
                        frames.front().filename().string() + " … " + frames.back().filename().string() + ")");
}

Stage MakeFramesStage(const FramesInput& input, const KeyframeOptions& options, int holdout_every) {
  if (input.images_dir.empty() == input.video.empty()) {
    throw InvalidArgument("frames: give exactly one of an image folder and a video");
  }
  if (holdout_every < 0 || holdout_every == 1)
    throw InvalidArgument("frames: --holdout must be 0 (none) or >= 2 (every K-th keyframe held out), got " +
                          std::to_string(holdout_every));
  options.Check();
  Stage stage;
  stage.name = "frames";
  stage.input_paths = {input.images_dir.empty() ? input.video : input.images_dir};
  stage.options = {{"keyframes", ToJson(options)}};
  // Recorded only when set, so that the manifests of runs without it stay
  // valid; a changed K changes the options hash and reruns the stage.
  if (holdout_every > 0) stage.options["holdout_every"] = holdout_every;
  if (!input.video.empty()) {
    stage.options["video"] = {{"start", input.selection.start},
                              {"end", input.selection.end},
                              {"step", input.selection.step},
                              {"max_count", input.selection.max_count}};
  }
  stage.run = [input, options, holdout_every](const StageContext& context) {
    if (input.video.empty()) {
      SelectFromImages(input.images_dir, options, holdout_every, context.output_dir);
    } else {
      SelectFromVideo(input, options, holdout_every, context.output_dir);
    }
  };
  return stage;
}

}  // namespace v2m::pipeline

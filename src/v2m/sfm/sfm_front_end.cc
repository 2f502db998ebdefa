#include "v2m/sfm/sfm_front_end.h"

#include "v2m/core/error.h"
#include "v2m/core/interrupt.h"
#include "v2m/core/logging.h"
#include "v2m/core/progress.h"
#include "v2m/io/image_io.h"

#include <fmt/format.h>

#include <algorithm>
#include <memory>

namespace v2m::sfm {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json PairsJson(const std::vector<PairMatches>& pairs, const std::vector<std::string>& names) {
  json out = json::array();
  for (const PairMatches& p : pairs) {
    json j = {{"images", {names[p.image1], names[p.image2]}},
              {"putative", p.putative}, {"verified", p.inliers.size()}};
    if (p.status != "ok") j["dropped"] = p.status;
    out.push_back(j);
  }
  return out;
}

FrontEndResult DescriptorFrontEnd(const std::vector<fs::path>& frames, const FrontEndOptions& options,
                                  const Intrinsics& initial) {
  std::vector<ImageFeatures> features;
  std::vector<std::string> names;
  Progress progress("sfm: features", static_cast<std::int64_t>(frames.size()));
  for (const fs::path& frame : frames) {
    ThrowIfInterrupted();
    const cv::Mat image = io::ReadImage(frame);
    if (image.cols != initial.width || image.rows != initial.height)
      throw InvalidArgument(fmt::format("frame {} is {}x{} but the sequence is {}x{} (frames must be of one size)",
                                        frame.string(), image.cols, image.rows, initial.width, initial.height));
    features.push_back(ExtractFeatures(image, frame.filename().string(), options.descriptors));
    names.push_back(frame.filename().string());
    progress.Advance();
  }
  progress.Finish();
  DescriptorTrackResult d = BuildDescriptorTracks(features, names, initial, options.descriptors);
  FrontEndResult out;
  int verified_pairs = 0;
  for (const PairMatches& p : d.pairs) verified_pairs += p.status == "ok";
  out.summary = {{"features", d.features}, {"pairs", d.pairs.size()}, {"verified_pairs", verified_pairs},
                 {"inconsistent_tracks_dropped", d.inconsistent_tracks},
                 {"pairing", frames.size() <= static_cast<std::size_t>(options.descriptors.exhaustive_up_to)
                                 ? "every pair; the frames ordered along the strongest chain of matches"
                                 : fmt::format("each frame with the next {}{}", options.descriptors.neighbours,
                                               options.descriptors.loop ? ", wrapping around" : "")},
                 {"order", d.tracks.frame_names},
                 {"per_pair", PairsJson(d.pairs, names)}};
  out.tracks = std::move(d.tracks);
  out.stats = std::move(d.stats);
  out.used = FrontEnd::kDescriptors;
  return out;
}

}  // namespace

FrontEnd ParseFrontEnd(const std::string& name) {
  if (name == "auto") return FrontEnd::kAuto;
  if (name == "klt") return FrontEnd::kKlt;
  if (name == "descriptors") return FrontEnd::kDescriptors;
  throw InvalidArgument("sfm matcher '" + name + "': expected auto, klt or descriptors");
}

const char* ToString(FrontEnd front_end) {
  switch (front_end) {
    case FrontEnd::kAuto: return "auto";
    case FrontEnd::kKlt: return "klt";
    case FrontEnd::kDescriptors: return "descriptors";
  }
  return "?";
}

void FrontEndOptions::Check() const {
  descriptors.Check();
  if (probe_frames < 2) throw InvalidArgument(fmt::format("sfm front end: probe_frames {}: expected >= 2", probe_frames));
  if (!(min_continued_fraction >= 0 && min_continued_fraction <= 1))
    throw InvalidArgument(fmt::format("sfm front end: min_continued_fraction {}: expected in [0, 1]",
                                      min_continued_fraction));
}

double MedianContinuedFraction(const std::vector<FrameTrackStats>& stats) {
  std::vector<double> fractions;
  for (std::size_t f = 1; f < stats.size(); ++f)
    fractions.push_back(stats[f - 1].alive > 0 ? double(stats[f].tracked) / stats[f - 1].alive : 0.0);
  if (fractions.empty()) return 0;
  const auto mid = fractions.begin() + static_cast<std::ptrdiff_t>(fractions.size() / 2);
  std::nth_element(fractions.begin(), mid, fractions.end());
  return *mid;
}

FrontEndResult TrackFrames(const std::vector<fs::path>& frames, const TrackerOptions& tracker_options,
                           const FrontEndOptions& options, const Intrinsics& initial) {
  options.Check();
  if (options.method == FrontEnd::kDescriptors) {
    FrontEndResult out = DescriptorFrontEnd(frames, options, initial);
    out.summary["method"] = "descriptors";
    out.summary["why"] = "asked for (--matcher descriptors)";
    return out;
  }
  SequenceTracker tracker(tracker_options);
  const bool probing = options.method == FrontEnd::kAuto;
  const std::size_t probe = probing ? std::min(frames.size(), static_cast<std::size_t>(options.probe_frames)) : 0;
  Progress progress("sfm: tracking", static_cast<std::int64_t>(frames.size()));
  double continued = -1;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    ThrowIfInterrupted();
    tracker.AddFrame(io::ReadImage(frames[i]), frames[i].filename().string());
    progress.Advance();
    if (i + 1 != probe) continue;
    continued = MedianContinuedFraction(tracker.frame_stats());
    if (continued >= options.min_continued_fraction) continue;
    progress.Finish();
    V2M_LOG_INFO("sfm: KLT continues a median {:.0f} % of its tracks between the first {} frames (< {:.0f} %): not a "
                 "video; matching descriptors between neighbouring images instead",
                 100 * continued, probe, 100 * options.min_continued_fraction);
    FrontEndResult out = DescriptorFrontEnd(frames, options, initial);
    out.summary["method"] = "descriptors";
    out.summary["why"] = fmt::format("auto: KLT continued a median {:.3f} of its tracks between the first {} frames, "
                                     "below {}", continued, probe, options.min_continued_fraction);
    return out;
  }
  progress.Finish();
  FrontEndResult out;
  out.stats = tracker.frame_stats();
  out.tracks = tracker.Finish();
  out.used = FrontEnd::kKlt;
  out.summary = {{"method", "klt"},
                 {"why", probing ? fmt::format("auto: KLT continued a median {:.3f} of its tracks between the first {} "
                                               "frames", continued, probe)
                                 : "asked for (--matcher klt)"}};
  return out;
}

}  // namespace v2m::sfm

// `video2mesh eval --poses A --reference-poses B`: one pose source scored
// against another (e.g. COLMAP's model, or ours, against ground-truth
// cameras given as par:FILE or colmap:DIR) the way `sfm --reference` scores
// its own model, so that two structure-from-motion programs are compared by
// one code path: frames registered, rotation and centre errors after the
// robust 7-DoF similarity of the camera centres (eval/pose_alignment.h,
// trimmed refit as in sfm_job.cc), focal length against the reference's, and
// the mean reprojection error of A's own points.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace v2m::cli {

// Images pair by file name, else by stem. `images` is the folder the sources'
// image names refer to (needed for par: and projmatrix: sources; empty = the
// par file's folder). Prints a table; returns every figure. InvalidArgument
// when fewer than 3 images of A have a reference pose.
nlohmann::json EvaluatePoseSources(const std::string& estimate, const std::string& reference,
                                   const std::filesystem::path& images);

}  // namespace v2m::cli

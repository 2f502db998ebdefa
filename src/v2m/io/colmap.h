// Reading and writing COLMAP sparse models (cameras, images, points3D), in
// COLMAP's text format (*.txt) and binary format (*.bin, as COLMAP 3.8 writes
// it, little-endian), into and from v2m::SparseModel.
//
// Camera models: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV and
// FULL_OPENCV (whose k4, k5, k6 must be 0 — v2m::Intrinsics has no rational
// terms). Parameters map to Intrinsics as: f → fx = fy; k → k1; k1, k2;
// OPENCV k1, k2, p1, p2; FULL_OPENCV adds k3. Width and height come from the
// camera entry.
//
// Pixel convention: COLMAP puts the centre of the top-left pixel at
// (0.5, 0.5), v2m at (0, 0). These functions (and only these) convert:
// reading subtracts 0.5 from cx, cy and every 2D point, writing adds 0.5.
// Exactness of the shift: a COLMAP coordinate a with 0.25 <= a < 2^52 survives
// read → write bit for bit ((a - 0.5) is exact there), so text ↔ binary
// conversions of a model are byte-exact for such coordinates. For smaller or
// negative COLMAP coordinates (points left of or above the image) and for
// v2m → COLMAP → v2m, the last bit may change.
//
// Readers validate everything and throw v2m::FormatError with the file name
// and the line (text) or byte offset (binary) and what was expected; a
// missing file throws v2m::IoError. After parsing they call
// SparseModel::Validate for the cross-references. Writers write each file
// atomically (v2m::WriteFileAtomically), entries sorted by id, doubles in
// the shortest form that reads back to the same value.
#pragma once

#include "v2m/core/sparse_model.h"

#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace v2m::io {

enum class ColmapFormat { kText, kBinary };

// Reads the binary model when cameras.bin, images.bin and points3D.bin all
// exist in `dir`, else the text model when all three .txt exist; otherwise
// throws IoError listing the missing files.
SparseModel ReadColmapModel(const std::filesystem::path& dir);

// Read dir/{cameras,images,points3D}.txt.
SparseModel ReadColmapText(const std::filesystem::path& dir);
// Read dir/{cameras,images,points3D}.bin.
SparseModel ReadColmapBinary(const std::filesystem::path& dir);

// Creates `dir` if needed and writes the three files of `format` there.
// Throws InvalidArgument when the model cannot be written faithfully: a
// camera whose intrinsics its model cannot represent (skew, or distortion or
// fx != fy the model lacks), an image whose name is empty or contains control
// characters or leading/trailing blanks, or whose points2d and point3d_ids
// differ in length. Throws IoError when a file cannot be written.
void WriteColmapModel(const SparseModel& model, const std::filesystem::path& dir,
                      ColmapFormat format);

// True when `dir` holds all three .bin or all three .txt files.
bool IsColmapModelDir(const std::filesystem::path& dir);

// Shared by colmap_text.cc and colmap_binary.cc; not part of the API.
namespace colmap_internal {

inline constexpr double kPixelOffset = 0.5;  // COLMAP coordinate = v2m coordinate + 0.5
inline constexpr const char* kCamerasName = "cameras";
inline constexpr const char* kImagesName = "images";
inline constexpr const char* kPointsName = "points3D";


// The COLMAP parameter vector of a camera, already shifted to COLMAP's pixel
// convention. Throws InvalidArgument when the model cannot represent the
// intrinsics.
std::vector<double> ColmapParams(const SparseCamera& camera);

// Fills `intrinsics` from COLMAP parameters (shifting cx, cy to v2m's
// convention). Returns "" on success, else what was expected (the caller adds
// the file and line or offset).
std::string IntrinsicsFromColmapParams(CameraModel model, std::span<const double> params,
                                       std::int64_t width, std::int64_t height,
                                       Intrinsics* intrinsics);

// Throws InvalidArgument unless every camera and image can be written.
void CheckWritable(const SparseModel& model);

// After reading `dir`'s model (from `images_file`): every image's quaternion
// normalised, refused (GeometryError naming the file and image) when its norm
// is off 1 by more than kRotationRepairTolerance, one warning when some were
// off by more than kRotationRoundingTolerance; one warning naming the files
// of newer COLMAP versions (rigs, frames) that are not read.
void AcceptRoundedModel(SparseModel* model, const std::filesystem::path& dir,
                        const std::filesystem::path& images_file);

void WriteColmapText(const SparseModel& model, const std::filesystem::path& dir);
void WriteColmapBinary(const SparseModel& model, const std::filesystem::path& dir);

}  // namespace colmap_internal
}  // namespace v2m::io

// Depth and confidence maps on disk, chosen by extension:
//
//   .pfm  Portable Float Map. Header "Pf\n<width> <height>\n<scale>\n" then
//         float32 pixels, rows stored bottom-to-top; a negative scale means
//         little-endian data, a positive one big-endian. Depth maps are
//         greyscale ("Pf"); colour PFM ("PF") is rejected for depth.
//   .bin  COLMAP's dense float layout (colmap/mvs/mat.h): ASCII header
//         "<width>&<height>&<channels>&" then little-endian float32 data,
//         channel-planar, rows top-to-bottom. Depth maps have one channel.
//
// Writers are bit-exact (the values written read back identically) and
// atomic. Readers check every size against the file and throw
// v2m::FormatError ("FILE: at byte N: ...") on a corrupt header, a size the
// data does not match, or a wrong channel count; v2m::IoError when the file
// cannot be read; v2m::InvalidArgument for an extension that is neither.
#pragma once

#include "v2m/core/depth_map.h"

#include <opencv2/core.hpp>

#include <filesystem>
#include <string>

namespace v2m::io {

// Non-finite depths (PFM producers often mark holes with inf) read as 0 = unknown.
DepthMap ReadDepthMap(const std::filesystem::path& path);

// The depth map of frame `stem` in `dir`: <stem>.depth.bin, else <stem>.pfm,
// else <stem>.bin; empty when there is none.
std::filesystem::path FindDepthMap(const std::filesystem::path& dir, const std::string& stem);
void WriteDepthMap(const std::filesystem::path& path, const DepthMap& depth);

// The confidence channel of `depth` in the same formats; InvalidArgument when
// `depth` has none.
void WriteConfidenceMap(const std::filesystem::path& path, const DepthMap& depth);
// Reads a one-channel map into depth.confidence(); FormatError if its size
// differs from the depth map's. Non-finite values read as 0.
void ReadConfidenceInto(const std::filesystem::path& path, DepthMap& depth);

// Any float map in either format as CV_32FC(channels), rows top-to-bottom,
// channels in file order, values untouched. PFM "PF" gives three channels.
cv::Mat ReadFloatImage(const std::filesystem::path& path);
// CV_32FC1 or CV_32FC3 (.pfm) or any CV_32FC(n) (.bin).
void WriteFloatImage(const std::filesystem::path& path, const cv::Mat& image);

// A picture of the depth map for people: inverse depth normalised between its
// 2nd and 98th percentiles, coloured with the TURBO map (near = red, far =
// blue), unknown pixels black. The codec follows the extension (PNG normally).
void WriteDepthPreview(const std::filesystem::path& path, const DepthMap& depth);

}  // namespace v2m::io

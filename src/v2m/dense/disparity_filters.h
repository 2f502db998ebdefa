// Post-processing of binocular disparity maps (row-major W × H arrays):
// left–right consistency, 3×3 median, optional hole filling.
#pragma once

#include <cstdint>

namespace v2m::dense {

// Cross-check (3.2): the left pixel x with integer disparity d = left[x] is
// consistent iff the right pixel x − d exists and |d − right[x − d]| ≤
// max_diff. When x − d < 0 (the match is left of the right image, so there is
// nothing to check against) the pixel is kept iff keep_out_of_frame.
// Inconsistent pixels get valid = 0 (others are left as they are). Returns the
// number of pixels it invalidated.
long long LeftRightCheck(const std::int16_t* left, const std::int16_t* right, int width, int height, int max_diff,
                         bool keep_out_of_frame, std::uint8_t* valid);
// The same for one row (rows are independent): what the SGM row sink calls,
// so that the right image's disparities never need a W × H map.
int LeftRightCheckRow(const std::int16_t* left, const std::int16_t* right, int width, int max_diff,
                      bool keep_out_of_frame, std::uint8_t* valid);

// Replaces every valid pixel by the median of the valid pixels of its 3×3
// neighbourhood (the lower median for an even count); invalid pixels stay.
void MedianFilter3x3(float* disparity, const std::uint8_t* valid, int width, int height);

// Fills invalid pixels along each row with the smaller (farther) of the
// nearest valid disparities to the left and to the right — occlusions belong
// to the background. Rows without a valid pixel stay empty. Marks filled
// pixels with valid = 2.
void FillInvalid(float* disparity, std::uint8_t* valid, int width, int height);

}  // namespace v2m::dense

// Rigid world→camera transformation x_cam = R·X + t, and the decomposition
// of a 3×4 projection matrix into K, R, t.
#pragma once

#include "v2m/core/types.h"

#include <string>

namespace v2m {

struct Pose {
  Mat3d R = Mat3d::Identity();
  Vec3d t = Vec3d::Zero();

  static Pose FromCenter(const Mat3d& R, const Vec3d& center) { return {R, -R * center}; }
  // Unit quaternion (w, x, y, z), normalised here; throws GeometryError when zero or non-finite.
  static Pose FromQuaternion(const Vec4d& qwxyz, const Vec3d& t);
  Vec4d Quaternion() const;  // (w, x, y, z)

  Vec3d Center() const { return -R.transpose() * t; }
  Vec3d Transform(const Vec3d& world) const { return R * world + t; }
  Mat34d Matrix() const;  // [R | t]

  // (a * b) maps X first by b, then by a.
  Pose operator*(const Pose& b) const { return {R * b.R, R * b.t + t}; }
  Pose Inverse() const { return {R.transpose(), -R.transpose() * t}; }
};

// True when R is orthonormal with det +1 within `tolerance`.
bool IsRotation(const Mat3d& R, double tolerance = 1e-6);
// How far R is from a rotation: max(max |RᵀR − I|, |det R − 1|); +∞ when R is
// not finite. The measure IsRotation compares with its tolerance.
double RotationDeviation(const Mat3d& R);
// The rotation nearest to R in the Frobenius norm (polar factor by SVD, with
// det +1). For R already a rotation it returns R up to rounding.
Mat3d NearestRotation(const Mat3d& R);

// The input policy for rotations and quaternions written by other tools
// (docs/formats.md, "Rounding in poses"): up to kRoundingTolerance they are
// used as they are, up to kRepairTolerance they are re-orthonormalised (or
// normalised) with one warning per file, beyond it they are refused.
inline constexpr double kRotationRoundingTolerance = 1e-7;
inline constexpr double kRotationRepairTolerance = 1e-4;
// Throws GeometryError naming `what` unless R is a rotation and t is finite.
void ValidatePose(const Pose& pose, const std::string& what, double tolerance = 1e-6);

struct ProjectionDecomposition {
  Mat3d K;  // upper triangular, K(0,0) > 0, K(1,1) > 0, K(2,2) = 1
  Pose pose;  // det R = +1
};
// RQ decomposition of P (any scale, any sign) into K [R | t] with positive
// focal lengths and a proper rotation. Throws GeometryError if P's left 3×3
// block is singular or P is not finite.
ProjectionDecomposition DecomposeProjection(const Mat34d& P);

}  // namespace v2m

#include "v2m/core/pose.h"

#include "v2m/core/error.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

namespace v2m {

Pose Pose::FromQuaternion(const Vec4d& q, const Vec3d& t) {
  const double norm = q.norm();
  if (!(norm > 0) || !std::isfinite(norm)) throw GeometryError("quaternion is zero or not finite");
  const Eigen::Quaterniond quat(q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm);
  return {quat.toRotationMatrix(), t};
}

Vec4d Pose::Quaternion() const {
  const Eigen::Quaterniond q(R);
  return {q.w(), q.x(), q.y(), q.z()};
}

Mat34d Pose::Matrix() const {
  Mat34d m;
  m.leftCols<3>() = R;
  m.col(3) = t;
  return m;
}

bool IsRotation(const Mat3d& R, double tolerance) {
  if (!R.allFinite()) return false;
  return (R.transpose() * R - Mat3d::Identity()).cwiseAbs().maxCoeff() <= tolerance &&
         std::abs(R.determinant() - 1) <= tolerance;
}

double RotationDeviation(const Mat3d& R) {
  if (!R.allFinite()) return std::numeric_limits<double>::infinity();
  return std::max((R.transpose() * R - Mat3d::Identity()).cwiseAbs().maxCoeff(), std::abs(R.determinant() - 1));
}

Mat3d NearestRotation(const Mat3d& R) {
  const Eigen::JacobiSVD<Mat3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3d D = Mat3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

void ValidatePose(const Pose& pose, const std::string& what, double tolerance) {
  if (!pose.R.allFinite() || !pose.t.allFinite()) throw GeometryError(what + ": pose has non-finite values");
  if (!IsRotation(pose.R, tolerance))
    throw GeometryError(what + ": R is not a rotation (needs RᵀR = I and det R = +1; det R = " +
                        std::to_string(pose.R.determinant()) + ")");
}

ProjectionDecomposition DecomposeProjection(const Mat34d& P_in) {
  if (!P_in.allFinite()) throw GeometryError("projection matrix has non-finite entries");
  Mat3d M = P_in.leftCols<3>();
  Vec3d p4 = P_in.col(3);
  const double scale = M.norm();
  if (!(std::abs(M.determinant()) > 1e-12 * scale * scale * scale))
    throw GeometryError("projection matrix is singular (its left 3x3 block has no inverse)");
  // P is defined up to scale: a negative determinant is fixed by negating P,
  // which makes det R = +1 once K has a positive diagonal.
  if (M.determinant() < 0) {
    M = -M;
    p4 = -p4;
  }
  // RQ decomposition via QR of the row-flipped transpose: with J the
  // anti-identity, (J M)ᵀ = Q U gives M = (J Uᵀ J)(J Qᵀ).
  Mat3d J = Mat3d::Zero();
  J(0, 2) = J(1, 1) = J(2, 0) = 1;
  Eigen::HouseholderQR<Mat3d> qr((J * M).transpose());
  const Mat3d Q = qr.householderQ();
  const Mat3d U = qr.matrixQR().triangularView<Eigen::Upper>();
  Mat3d K = J * U.transpose() * J;
  Mat3d R = J * Q.transpose();
  const Vec3d signs(K(0, 0) < 0 ? -1 : 1, K(1, 1) < 0 ? -1 : 1, K(2, 2) < 0 ? -1 : 1);
  K = K * signs.asDiagonal();
  R = signs.asDiagonal() * R;
  const Vec3d t = K.triangularView<Eigen::Upper>().solve(p4);
  K /= K(2, 2);
  if (R.determinant() < 0) throw GeometryError("projection matrix decomposition gave a reflection");
  return {K, {R, t}};
}

}  // namespace v2m

// Refinement of points alone, with the poses and the camera held: the step
// of a budgeted bundle adjustment (bundle_adjustment.h) that brings the
// points left out of the joint solve into agreement with the new poses.
//
// The points are independent of each other, so each is a 3-parameter robust
// least-squares problem: Levenberg–Marquardt on its 3×3 normal equations
// (iteratively reweighted by the loss, as Ceres does without its curvature
// correction), the points in parallel. It replaced one Ceres problem of all
// their observations (in a 5-frame merge about four times the joint solve's
// residuals): the hierarchical SfM of v2m_bench_sfm_ba at 100 frames went
// from 9.4 to 7.3 s of CPU with the same errors. Every point depends on its
// own observations only, so the result does not depend on the thread count.
#pragma once

#include "v2m/sfm/camera_model.h"
#include "v2m/sfm/reconstruction.h"

#include <vector>

namespace ceres {
class LossFunction;
}

namespace v2m::sfm {

struct PointRefinementOptions {
  // Robust loss of the squared residual norm (px²); nullptr = least squares.
  const ceres::LossFunction* loss = nullptr;
  int max_iterations = 20;
  // Stop when an accepted step lowers the point's cost by less than this
  // fraction of it.
  double function_tolerance = 1e-6;
};

// Refines rec.points[id].xyz for each of `ids` against the poses of its
// observations and `rec.intrinsics` under `model`. Observations behind their
// camera are left out; a point with fewer than 2 in front is left as it is,
// and a step that would put the point behind one of them is rejected.
// Returns how many points were refined. The ids must exist in rec.points,
// and every frame they observe must have a pose (GeometryError otherwise).
int RefinePointsWithPosesHeld(Reconstruction& rec, const std::vector<int>& ids, const CameraModel& model,
                              const PointRefinementOptions& options);

}  // namespace v2m::sfm

#include "v2m/synth/flight_path.h"

#include "v2m/core/error.h"
#include "v2m/synth/format.h"

#include <algorithm>
#include <cmath>

namespace v2m::synth {

namespace {
constexpr double kPi = 3.14159265358979323846;
double Radians(double deg) { return deg * kPi / 180.0; }
}  // namespace

PathKind ParsePathKind(const std::string& name) {
  if (name == "orbit") return PathKind::kOrbit;
  if (name == "lawnmower") return PathKind::kLawnmower;
  if (name == "line") return PathKind::kLine;
  if (name == "walk") return PathKind::kWalk;
  throw InvalidArgument("--path '" + name + "': expected orbit, lawnmower, line or walk");
}

const char* ToString(PathKind kind) {
  switch (kind) {
    case PathKind::kOrbit: return "orbit";
    case PathKind::kLawnmower: return "lawnmower";
    case PathKind::kLine: return "line";
    case PathKind::kWalk: return "walk";
  }
  return "?";
}

void FlightOptions::Check() const {
  if (frames < 2) throw InvalidArgument("--frames " + std::to_string(frames) + ": at least 2 frames are needed");
  if (!(altitude > 0) || !std::isfinite(altitude))
    throw InvalidArgument("--altitude " + Num(altitude) + ": expected a positive height in metres");
  if (!(tilt_deg >= 0 && tilt_deg <= 89))
    throw InvalidArgument("--tilt " + Num(tilt_deg) + ": expected degrees from the nadir in [0, 89]");
  if (!(strip_spacing >= 0) || !std::isfinite(strip_spacing))
    throw InvalidArgument("strip spacing " + Num(strip_spacing) + ": expected >= 0");
}

Intrinsics MakeIntrinsics(int width, int height, double horizontal_fov_deg) {
  if (width <= 0 || height <= 0)
    throw InvalidArgument("--size " + std::to_string(width) + "x" + std::to_string(height) +
                          ": width and height must be positive");
  if (!(horizontal_fov_deg > 1 && horizontal_fov_deg < 170))
    throw InvalidArgument("--fov " + Num(horizontal_fov_deg) + ": expected degrees in (1, 170)");
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = 0.5 * width / std::tan(0.5 * Radians(horizontal_fov_deg));
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

Pose LookPose(const Vec3d& centre, double heading, double tilt) {
  const Vec3d h(std::cos(heading), std::sin(heading), 0);
  const Vec3d forward = std::cos(tilt) * Vec3d(0, 0, -1) + std::sin(tilt) * h;
  const Vec3d right(std::sin(heading), -std::cos(heading), 0);
  const Vec3d down = forward.cross(right);
  Mat3d R;
  R.row(0) = right.transpose();
  R.row(1) = down.normalized().transpose();
  R.row(2) = forward.normalized().transpose();
  return Pose::FromCenter(R, centre);
}

Pose InterpolatePose(const Pose& a, const Pose& b, double t) {
  const Eigen::Quaterniond qa(a.R), qb(b.R);
  const Mat3d R = qa.slerp(t, qb).normalized().toRotationMatrix();
  const Vec3d c = (1 - t) * a.Center() + t * b.Center();
  return Pose::FromCenter(R, c);
}

namespace {

std::vector<Pose> Orbit(const FlightOptions& o, const ViewHints& hints) {
  const double tilt = Radians(o.tilt_deg);
  const double min_radius = 0.2 * std::min(hints.half_extent.x(), hints.half_extent.y());
  const double radius = std::max(o.altitude * std::tan(tilt), min_radius);
  std::vector<Pose> poses;
  for (int i = 0; i < o.frames; ++i) {
    const double phi = -0.5 * kPi + 2 * kPi * i / o.frames;  // start south of the centre
    const Vec3d c = hints.centre + Vec3d(radius * std::cos(phi), radius * std::sin(phi), 0) +
                    Vec3d(0, 0, o.altitude);
    poses.push_back(LookPose(c, phi + kPi, tilt));
  }
  return poses;
}

// A polyline / arc path sampled by arc length.
struct Segment {
  bool arc = false;
  Vec2d a = Vec2d::Zero(), b = Vec2d::Zero();  // line: from a to b
  Vec2d centre = Vec2d::Zero();                // arc: centre, radius, start angle, signed sweep
  double radius = 0, start = 0, sweep = 0;
  double Length() const { return arc ? std::abs(sweep) * radius : (b - a).norm(); }
  void At(double s, Vec2d* p, double* heading) const {
    if (!arc) {
      const Vec2d d = (b - a).normalized();
      *p = a + s * d;
      *heading = std::atan2(d.y(), d.x());
    } else {
      const double ang = start + (sweep > 0 ? 1 : -1) * s / radius;
      *p = centre + radius * Vec2d(std::cos(ang), std::sin(ang));
      *heading = ang + (sweep > 0 ? 0.5 * kPi : -0.5 * kPi);
    }
  }
};

std::vector<Pose> Lawnmower(const FlightOptions& o, const ViewHints& hints, const Intrinsics& k) {
  const double tilt = Radians(o.tilt_deg);
  const double hx = hints.half_extent.x(), hy = hints.half_extent.y();
  double spacing = o.strip_spacing;
  if (spacing <= 0) {
    const double slant = o.altitude / std::cos(tilt);
    spacing = 0.5 * slant * k.width / k.fx;  // half the across-track footprint
  }
  const int strips = std::max(2, static_cast<int>(std::lround(2 * hy / spacing)) + 1);
  const double step = 2 * hy / (strips - 1);
  std::vector<Segment> path;
  for (int s = 0; s < strips; ++s) {
    const double y = hints.centre.y() - hy + s * step;
    const double x0 = hints.centre.x() - hx, x1 = hints.centre.x() + hx;
    Segment line;
    line.a = (s % 2 == 0) ? Vec2d(x0, y) : Vec2d(x1, y);
    line.b = (s % 2 == 0) ? Vec2d(x1, y) : Vec2d(x0, y);
    path.push_back(line);
    if (s + 1 < strips) {
      Segment turn;
      turn.arc = true;
      turn.radius = 0.5 * step;
      turn.centre = Vec2d(line.b.x(), y + 0.5 * step);
      // East end: from −90° to +90° counter-clockwise; west end: from −90° to 90° clockwise (via 180°).
      turn.start = -0.5 * kPi;
      turn.sweep = (s % 2 == 0) ? kPi : -kPi;
      path.push_back(turn);
    }
  }
  double total = 0;
  for (const Segment& seg : path) total += seg.Length();
  std::vector<Pose> poses;
  for (int i = 0; i < o.frames; ++i) {
    double s = total * i / (o.frames - 1);
    std::size_t j = 0;
    while (j + 1 < path.size() && s > path[j].Length()) s -= path[j++].Length();
    s = std::min(s, path[j].Length());
    Vec2d p;
    double heading;
    path[j].At(s, &p, &heading);
    poses.push_back(LookPose(Vec3d(p.x(), p.y(), hints.centre.z() + o.altitude), heading, tilt));
  }
  return poses;
}

std::vector<Pose> Line(const FlightOptions& o, const ViewHints& hints) {
  const double tilt = Radians(o.tilt_deg);
  const double offset = hints.line_offset > 0 ? hints.line_offset : o.altitude * std::tan(tilt);
  const double hx = hints.half_extent.x();
  std::vector<Pose> poses;
  for (int i = 0; i < o.frames; ++i) {
    const double x = hints.centre.x() - hx + 2 * hx * i / (o.frames - 1);
    poses.push_back(LookPose(Vec3d(x, hints.centre.y() - offset, hints.centre.z() + o.altitude), 0.5 * kPi, tilt));
  }
  return poses;
}

std::vector<Pose> Walk(const FlightOptions& o, const ViewHints& hints) {
  const double rx = hints.half_extent.x(), ry = hints.half_extent.y();
  std::vector<Pose> poses;
  for (int i = 0; i < o.frames; ++i) {
    const double s = static_cast<double>(i) / o.frames;  // a closed loop
    const double phi = -0.5 * kPi + 2 * kPi * s;
    const double along = std::atan2(ry * std::cos(phi), -rx * std::sin(phi));  // direction of walking
    const Vec2d outward = Vec2d(std::cos(along - 0.5 * kPi), std::sin(along - 0.5 * kPi));
    // The step: a sway across the path and a bob, 24 steps a loop.
    const double step = 2 * kPi * 24 * s;
    const Vec2d xy = Vec2d(hints.centre.x() + rx * std::cos(phi), hints.centre.y() + ry * std::sin(phi)) +
                     0.04 * std::sin(0.5 * step) * outward;
    const double z = hints.centre.z() + o.altitude + 0.02 * std::cos(step);
    const double heading = along + Radians(35) + Radians(45) * std::sin(2 * kPi * 3 * s);
    const double tilt = Radians(o.tilt_deg) + Radians(8) * std::sin(2 * kPi * 2 * s + 1.0);
    const double roll = Radians(2) * std::sin(2 * kPi * 5 * s + 0.5);
    Pose p = LookPose(Vec3d(xy.x(), xy.y(), z), heading, std::clamp(tilt, 0.0, Radians(89)));
    const Vec3d c = p.Center();
    p = Pose::FromCenter(Eigen::AngleAxisd(roll, Vec3d::UnitZ()).toRotationMatrix() * p.R, c);
    poses.push_back(p);
  }
  return poses;
}

}  // namespace

std::vector<Pose> MakeFlightPath(const FlightOptions& options, const ViewHints& hints, const Intrinsics& k) {
  options.Check();
  switch (options.path) {
    case PathKind::kOrbit: return Orbit(options, hints);
    case PathKind::kLawnmower: return Lawnmower(options, hints, k);
    case PathKind::kLine: return Line(options, hints);
    case PathKind::kWalk: return Walk(options, hints);
  }
  throw InvalidArgument("unknown path");
}

}  // namespace v2m::synth

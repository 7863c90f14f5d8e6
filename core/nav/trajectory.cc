#include "core/nav/trajectory.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <utility>

#include "core/util/error.h"

namespace boresight {
namespace {

std::string FormatTime(double t) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6f", t);
  return buffer;
}

// sin(x) for x >= 0: Taylor series to x^9 below 0.1 rad (truncation < 3e-19 relative), the
// library function above. Slerp angles between 200 Hz records are almost always tiny. The
// series multiplies by the constants' reciprocals (dividing, an interpolation took 24 ns,
// now 19.5).
inline double FastSin(double x) {
  if (x < 0.1) {
    constexpr double k6 = 1.0 / 6.0, k20 = 1.0 / 20.0, k42 = 1.0 / 42.0, k72 = 1.0 / 72.0;
    const double x2 = x * x;
    return x * (1.0 - x2 * k6 * (1.0 - x2 * k20 * (1.0 - x2 * k42 * (1.0 - x2 * k72))));
  }
  return std::sin(x);
}

inline Eigen::Matrix3d MatrixFromUnitQuaternion(double w, double x, double y, double z) {
  const double xx = x * x, yy = y * y, zz = z * z;
  const double xy = x * y, xz = x * z, yz = y * z;
  const double wx = w * x, wy = w * y, wz = w * z;
  Eigen::Matrix3d r;
  r << 1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy),  //
      2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx),   //
      2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy);
  return r;
}

LocalTangentFrame FrameFor(const std::vector<NavRecord>& records, TrajectoryOrigin origin) {
  if (records.empty()) return LocalTangentFrame(Geodetic{});
  return LocalTangentFrame(origin == TrajectoryOrigin::kFirstRecord
                               ? records.front().position
                               : Trajectory::CentreOf(records));
}

}  // namespace

void TrajectoryOptions::Check() const {
  Require(std::isfinite(max_gap_s) && max_gap_s > 0.0,
          "TrajectoryOptions.max_gap_s must be a positive number of seconds");
}

Trajectory::Trajectory() : frame_(Geodetic{}) {}

Trajectory::Trajectory(std::vector<NavRecord> records, std::string source_name,
                       TrajectoryOrigin origin)
    : Trajectory(std::move(records), std::move(source_name), TrajectoryOptions{origin}) {}

Trajectory::Trajectory(std::vector<NavRecord> records, std::string source_name,
                       const TrajectoryOptions& options)
    : records_(std::move(records)),
      source_name_(std::move(source_name)),
      options_(options),
      frame_(FrameFor(records_, options.origin)) {
  Build();
}

Trajectory::Trajectory(std::vector<NavRecord> records, std::string source_name,
                       const LocalTangentFrame& frame, const TrajectoryOptions& options)
    : records_(std::move(records)),
      source_name_(std::move(source_name)),
      options_(options),
      frame_(frame) {
  Build();
}

Geodetic Trajectory::CentreOf(const std::vector<NavRecord>& records) {
  if (records.empty()) throw Error("Trajectory::CentreOf: no records");
  // Longitudes relative to the first record, so a flight across the antimeridian (+-180 deg)
  // is centred where it is, not on the other side of the Earth.
  const double lon0 = records.front().position.longitude_rad;
  Geodetic lo{records.front().position.latitude_rad, 0.0, records.front().position.height_m};
  Geodetic hi = lo;
  for (const NavRecord& r : records) {
    const double lon = WrapAngleRad(r.position.longitude_rad - lon0);
    lo.latitude_rad = std::min(lo.latitude_rad, r.position.latitude_rad);
    lo.longitude_rad = std::min(lo.longitude_rad, lon);
    lo.height_m = std::min(lo.height_m, r.position.height_m);
    hi.latitude_rad = std::max(hi.latitude_rad, r.position.latitude_rad);
    hi.longitude_rad = std::max(hi.longitude_rad, lon);
    hi.height_m = std::max(hi.height_m, r.position.height_m);
  }
  return Geodetic{0.5 * (lo.latitude_rad + hi.latitude_rad),
                  WrapAngleRad(lon0 + 0.5 * (lo.longitude_rad + hi.longitude_rad)),
                  0.5 * (lo.height_m + hi.height_m)};
}

void Trajectory::Build() {
  options_.Check();
  const std::size_t n = records_.size();
  if (n < 2) {
    throw Error(FileErrorMessage(
        source_name_, "a trajectory needs at least 2 records, got " + std::to_string(n)));
  }
  times_.resize(n);
  local_from_body_.resize(n);
  velocity_local_mps_.resize(n);
  has_recorded_velocity_ = false;
  has_recorded_rates_ = false;
  nodes_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const NavRecord& r = records_[i];
    const double t = r.time_gps_sow;
    if (!std::isfinite(t) || (i > 0 && !(t > times_[i - 1]))) {
      throw Error(FileErrorMessage(source_name_, "record " + std::to_string(i) + ": time " +
                                                     FormatTime(t) +
                                                     " s does not follow the previous record's " +
                                                     FormatTime(i > 0 ? times_[i - 1] : 0.0) +
                                                     " s (times must strictly increase)"));
    }
    times_[i] = t;
    const Eigen::Matrix3d nav_from_body =
        NavFromBodyRotation(r.roll_rad, r.pitch_rad, r.heading_rad);
    local_from_body_[i] = frame_.LocalFromBody(r.position, nav_from_body);
    // local_from_nav = local_from_body * body_from_nav.
    velocity_local_mps_[i] =
        local_from_body_[i].rotation * (nav_from_body.transpose() * r.velocity_ned_mps);
    if (r.velocity_ned_mps.squaredNorm() > 0) has_recorded_velocity_ = true;
    if (r.angular_rate_body_radps.squaredNorm() > 0) has_recorded_rates_ = true;
    Eigen::Quaterniond q(local_from_body_[i].rotation);
    q.normalize();
    if (i > 0) {
      const double* p = nodes_[i - 1].quaternion_wxyz;
      const double dot = p[0] * q.w() + p[1] * q.x() + p[2] * q.y() + p[3] * q.z();
      if (dot < 0.0) q.coeffs() = -q.coeffs();
    }
    Node& node = nodes_[i];
    node.quaternion_wxyz[0] = q.w();
    node.quaternion_wxyz[1] = q.x();
    node.quaternion_wxyz[2] = q.y();
    node.quaternion_wxyz[3] = q.z();
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    Node& a = nodes_[i];
    const Node& b = nodes_[i + 1];
    a.inverse_dt = 1.0 / (times_[i + 1] - times_[i]);
    if (times_[i + 1] - times_[i] > options_.max_gap_s) {
      a.gap_to_next = true;
      gaps_.emplace_back(times_[i], times_[i + 1]);
    }
    double diff2 = 0.0, sum2 = 0.0;
    for (int c = 0; c < 4; ++c) {
      const double d = b.quaternion_wxyz[c] - a.quaternion_wxyz[c];
      const double s = b.quaternion_wxyz[c] + a.quaternion_wxyz[c];
      diff2 += d * d;
      sum2 += s * s;
    }
    // Angle between the two unit quaternions, accurate for small angles too.
    a.omega_rad = 2.0 * std::atan2(std::sqrt(diff2), std::sqrt(sum2));
    a.inverse_sin_omega = a.omega_rad > 1e-12 ? 1.0 / std::sin(a.omega_rad) : 0.0;
  }
  if (n - 1 > std::numeric_limits<std::uint32_t>::max()) {
    throw Error(FileErrorMessage(source_name_, "too many trajectory records"));
  }
  const std::size_t buckets = n;
  bucket_rate_ = static_cast<double>(buckets) / (times_.back() - times_.front());
  bucket_interval_.resize(buckets + 1);
  std::size_t k = 0;
  for (std::size_t b = 0; b <= buckets; ++b) {
    const double start = times_.front() + static_cast<double>(b) / bucket_rate_;
    while (k + 2 < n && times_[k + 1] <= start) ++k;
    bucket_interval_[b] = static_cast<std::uint32_t>(k);
  }
}

double Trajectory::start_time() const { return empty() ? 0.0 : times_.front(); }
double Trajectory::end_time() const { return empty() ? 0.0 : times_.back(); }

bool Trajectory::InGap(double t) const {
  // First gap ending after t.
  const auto it = std::upper_bound(
      gaps_.begin(), gaps_.end(), t,
      [](double time, const std::pair<double, double>& gap) { return time < gap.second; });
  return it != gaps_.end() && t > it->first;
}

void Trajectory::ThrowInGap(std::size_t k, double t) const {
  std::ostringstream problem;
  problem << "time " << FormatTime(t) << " s falls in a " << times_[k + 1] - times_[k]
          << " s gap of the trajectory between records " << k << " (" << FormatTime(times_[k])
          << " s) and " << k + 1 << " (" << FormatTime(times_[k + 1])
          << " s), longer than max_gap_s = " << options_.max_gap_s << " s";
  throw Error(FileErrorMessage(source_name_.empty() ? "trajectory" : source_name_, problem.str()));
}

void Trajectory::ThrowOutside(double t) const {
  std::ostringstream problem;
  if (empty()) {
    problem << "no pose at time " << FormatTime(t) << " s: the trajectory is empty";
  } else {
    problem << "time " << FormatTime(t) << " s is outside the trajectory's span ["
            << FormatTime(start_time()) << ", " << FormatTime(end_time()) << "] s";
    if (std::isfinite(t)) {
      const double gap = t < start_time() ? start_time() - t : t - end_time();
      problem << " (" << gap << " s " << (t < start_time() ? "before its start" : "after its end")
              << ")";
    }
  }
  throw Error(FileErrorMessage(source_name_.empty() ? "trajectory" : source_name_, problem.str()));
}

std::size_t Trajectory::IntervalAt(double t) const {
  if (empty() || !(t >= times_.front() && t <= times_.back())) ThrowOutside(t);
  const std::size_t last = times_.size() - 2;
  const std::size_t b = std::min(static_cast<std::size_t>((t - times_.front()) * bucket_rate_),
                                 bucket_interval_.size() - 2);
  std::size_t k = bucket_interval_[b];
  while (k > 0 && times_[k] > t) --k;  // rounding at a bucket's edge
  const std::size_t end = std::min<std::size_t>(bucket_interval_[b + 1], last);
  if (end - k > 8) {
    // Dense bucket (irregular record times): binary search inside it.
    const auto it = std::upper_bound(times_.begin() + static_cast<std::ptrdiff_t>(k),
                                     times_.begin() + static_cast<std::ptrdiff_t>(end) + 1, t);
    const std::size_t j = static_cast<std::size_t>(it - times_.begin());
    return std::min(j == 0 ? 0 : j - 1, last);
  }
  while (k < end && times_[k + 1] <= t) ++k;
  return k;
}

// Inlined into both callers (all in this file): a call had cost the full pose a few ns.
__attribute__((always_inline)) inline QuaternionPose Trajectory::InterpolateQuaternion(
    std::size_t k, double t) const {
  auto node_quaternion = [&](std::size_t i) {
    const double* q = nodes_[i].quaternion_wxyz;
    return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  };
  const double t0 = times_[k];
  if (t == t0) return {node_quaternion(k), local_from_body_[k].translation};
  if (t == times_[k + 1]) return {node_quaternion(k + 1), local_from_body_[k + 1].translation};
  const Node& a = nodes_[k];
  if (a.gap_to_next) ThrowInGap(k, t);
  const Node& b = nodes_[k + 1];
  const double s = (t - t0) * a.inverse_dt;
  double wa, wb;
  if (a.inverse_sin_omega != 0.0) {
    wa = FastSin((1.0 - s) * a.omega_rad) * a.inverse_sin_omega;
    wb = FastSin(s * a.omega_rad) * a.inverse_sin_omega;
  } else {
    wa = 1.0 - s;
    wb = s;
  }
  const double* qa = a.quaternion_wxyz;
  const double* qb = b.quaternion_wxyz;
  QuaternionPose out;
  out.rotation = Eigen::Quaterniond(wa * qa[0] + wb * qb[0], wa * qa[1] + wb * qb[1],
                                    wa * qa[2] + wb * qb[2], wa * qa[3] + wb * qb[3]);
  const Eigen::Vector3d& pa = local_from_body_[k].translation;
  const Eigen::Vector3d& pb = local_from_body_[k + 1].translation;
  out.translation_m = pa + s * (pb - pa);
  return out;
}

PoseWithQuaternion Trajectory::Interpolate(std::size_t k, double t) const {
  // At a record: its own matrix (made from its attitude, not from the quaternion).
  if (t == times_[k]) {
    const double* q = nodes_[k].quaternion_wxyz;
    return {local_from_body_[k], Eigen::Quaterniond(q[0], q[1], q[2], q[3])};
  }
  if (t == times_[k + 1]) {
    const double* q = nodes_[k + 1].quaternion_wxyz;
    return {local_from_body_[k + 1], Eigen::Quaterniond(q[0], q[1], q[2], q[3])};
  }
  const QuaternionPose qp = InterpolateQuaternion(k, t);
  PoseWithQuaternion out;
  out.rotation_quaternion = qp.rotation;
  const Eigen::Quaterniond& q = out.rotation_quaternion;
  out.pose.rotation = MatrixFromUnitQuaternion(q.w(), q.x(), q.y(), q.z());
  out.pose.translation = qp.translation_m;
  return out;
}

Rigid3d Trajectory::LocalFromBodyAt(double t) const { return Interpolate(IntervalAt(t), t).pose; }

Trajectory::Motion Trajectory::MotionAt(double t) const {
  Motion m;
  const std::size_t k = IntervalAt(t);
  if (nodes_[k].gap_to_next && t != times_[k] && t != times_[k + 1]) ThrowInGap(k, t);
  if (!(has_recorded_velocity_ && has_recorded_rates_)) {
    // Central differences over 0.1 s (one-sided at the ends of the span).
    constexpr double kHalfWindowS = 0.05;
    const double a = std::max(times_.front(), t - kHalfWindowS);
    const double b = std::min(times_.back(), t + kHalfWindowS);
    if (b > a) {
      const Rigid3d pa = LocalFromBodyAt(a), pb = LocalFromBodyAt(b);
      m.velocity_local_mps = (pb.translation - pa.translation) / (b - a);
      const Eigen::AngleAxisd delta(pa.rotation.transpose() * pb.rotation);  // body_a <- body_b
      m.angular_rate_body_radps = delta.axis() * delta.angle() / (b - a);
    }
  }
  const double s = (t - times_[k]) * nodes_[k].inverse_dt;
  if (has_recorded_velocity_) {
    m.velocity_local_mps =
        velocity_local_mps_[k] + s * (velocity_local_mps_[k + 1] - velocity_local_mps_[k]);
  }
  if (has_recorded_rates_) {
    const Eigen::Vector3d& wa = records_[k].angular_rate_body_radps;
    const Eigen::Vector3d& wb = records_[k + 1].angular_rate_body_radps;
    m.angular_rate_body_radps = wa + s * (wb - wa);
  }
  return m;
}

__attribute__((always_inline)) inline std::size_t Trajectory::Cursor::IntervalFor(double t) {
  const Trajectory& tr = *trajectory_;
  const std::vector<double>& times = tr.times_;
  std::size_t k = interval_;
  if (k + 1 < times.size() && t >= times[k] && t <= times[k + 1]) return k;
  if (times.empty() || !(t >= times.front() && t <= times.back())) tr.ThrowOutside(t);
  // Step forward a few intervals (the usual case for time-ordered points), else search.
  const std::size_t last = times.size() - 2;
  if (t > times[k]) {
    for (int step = 0; step < 8 && k < last && t > times[k + 1]; ++step) ++k;
  }
  if (!(t >= times[k] && t <= times[k + 1])) k = tr.IntervalAt(t);
  interval_ = k;
  return k;
}

PoseWithQuaternion Trajectory::Cursor::LocalPoseAt(double t) {
  return trajectory_->Interpolate(IntervalFor(t), t);
}

QuaternionPose Trajectory::Cursor::LocalQuaternionPoseAt(double t) {
  return trajectory_->InterpolateQuaternion(IntervalFor(t), t);
}

std::string Trajectory::BriefReport() const {
  std::ostringstream out;
  if (empty()) return "empty trajectory";
  out << size() << " records, " << FormatTime(start_time()) << " .. " << FormatTime(end_time())
      << " s GPS (" << duration_s() << " s, "
      << (duration_s() > 0 ? static_cast<double>(size() - 1) / duration_s() : 0.0) << " Hz)";
  if (!gaps_.empty()) {
    double longest = 0.0;
    for (const auto& g : gaps_) longest = std::max(longest, g.second - g.first);
    out << ", " << gaps_.size() << " gap(s) > " << options_.max_gap_s << " s (longest " << longest
        << " s)";
  }
  if (!source_name_.empty()) out << " from " << source_name_;
  return out.str();
}

}  // namespace boresight

#include "core/sim/flight_path.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/geometry/geodesy.h"
#include "core/geometry/pose.h"
#include "core/util/error.h"

namespace boresight {
namespace {

using Eigen::Vector2d;

constexpr double kMaxClimbGradient = 0.5;  // climb per metre flown (about 27 deg)

double Mod2Pi(double a) {
  a = std::fmod(a, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  if (a > 2.0 * kPi - 1e-9) a = 0.0;  // a full turn from round-off is no turn
  return a;
}
Vector2d Dir(double angle) { return Vector2d(std::cos(angle), std::sin(angle)); }
Vector2d LeftNormal(double angle) { return Vector2d(-std::sin(angle), std::cos(angle)); }
double Angle(const Vector2d& v) { return std::atan2(v.y(), v.x()); }

struct Csc {
  double arc1 = 0, straight = 0, arc2 = 0;  // arc angles (rad), straight length (m)
  double turn1 = 1, turn2 = 1;              // +1 left, -1 right
  double straight_course = 0;
  bool valid = false;
  double Length(double r) const { return r * (arc1 + arc2) + straight; }
};

// The four CSC Dubins words from (p0, course0) to (p1, course1) with radius r.
Csc ShortestCsc(const Vector2d& p0, double c0, const Vector2d& p1, double c1, double r) {
  Csc best;
  double best_length = std::numeric_limits<double>::infinity();
  for (int word = 0; word < 4; ++word) {
    const double t1 = (word == 0 || word == 2) ? 1.0 : -1.0;  // LSL, RSR, LSR, RSL
    const double t2 = (word == 0 || word == 3) ? 1.0 : -1.0;
    const Vector2d centre0 = p0 + t1 * r * LeftNormal(c0);
    const Vector2d centre1 = p1 + t2 * r * LeftNormal(c1);
    const Vector2d d = centre1 - centre0;
    const double dist = d.norm();
    Csc csc;
    csc.turn1 = t1;
    csc.turn2 = t2;
    if (t1 == t2) {
      csc.straight = dist;
      csc.straight_course = dist > 1e-12 ? Angle(d) : c0;
    } else {
      if (dist < 2.0 * r) continue;
      csc.straight = std::sqrt(dist * dist - 4.0 * r * r);
      csc.straight_course = Angle(d) + t1 * std::atan2(2.0 * r, csc.straight);
    }
    csc.arc1 = Mod2Pi(t1 * (csc.straight_course - c0));
    csc.arc2 = Mod2Pi(t2 * (c1 - csc.straight_course));
    csc.valid = true;
    if (csc.Length(r) < best_length) {
      best_length = csc.Length(r);
      best = csc;
    }
  }
  return best;
}

}  // namespace

void FlightPathOptions::Check() const {
  Require(speed_mps > 0.1 && speed_mps < 100.0, "flight path: speed_mps must be in (0.1, 100)");
  Require(turn_radius_m >= 1.0 && turn_radius_m <= 1000.0,
          "flight path: turn_radius_m must be in [1, 1000]");
  Require(std::abs(roll_deg) < 45.0, "flight path: |roll_deg| must be < 45");
  Require(std::abs(pitch_deg) < 45.0, "flight path: |pitch_deg| must be < 45");
}

FlightPath::FlightPath(const std::vector<FlightLineSpec>& lines, const FlightPathOptions& options)
    : options_(options) {
  options.Check();
  Require(!lines.empty(), "flight path: at least one line is needed");
  for (size_t i = 0; i < lines.size(); ++i) {
    const FlightLineSpec& line = lines[i];
    const Vector2d d = line.end_en_m - line.start_en_m;
    Require(d.norm() >= 1.0, "flight path: line " + std::to_string(i) + " is shorter than 1 m");
    Require(std::isfinite(line.roll_offset_deg) && std::isfinite(line.pitch_offset_deg) &&
                std::isfinite(line.heading_offset_deg) &&
                std::abs(line.heading_offset_deg) <= 180.0 &&
                std::abs(options.roll_deg + line.roll_offset_deg) < 45.0 &&
                std::abs(options.pitch_deg + line.pitch_offset_deg) < 45.0,
            "flight path: line " + std::to_string(i) +
                ": roll and pitch (path value plus offset) must be within 45 deg, the heading "
                "offset within 180 deg");
    const double roll = DegToRad(options.roll_deg + line.roll_offset_deg);
    const double pitch = DegToRad(options.pitch_deg + line.pitch_offset_deg);
    const double course = Angle(d);
    if (i > 0) {
      const FlightLineSpec& prev = lines[i - 1];
      AddConnector(prev.end_en_m, Angle(prev.end_en_m - prev.start_en_m), line.start_en_m, course,
                   prev, line);
    }
    const double yaw = DegToRad(line.heading_offset_deg);
    heights_.push_back(HeightPiece{total_length_m_, total_length_m_ + d.norm(), line.height_m,
                                   line.height_m, roll, roll, pitch, pitch, yaw, yaw});
    Segment seg;
    seg.s0 = total_length_m_;
    seg.length = d.norm();
    seg.a = line.start_en_m;
    seg.angle0 = course;
    seg.height_piece = static_cast<int>(heights_.size()) - 1;
    seg.line_index = static_cast<int>(i);
    segments_.push_back(seg);
    line_intervals_.push_back(LineInterval{static_cast<int>(i),
                                           total_length_m_ / options_.speed_mps,
                                           (total_length_m_ + d.norm()) / options_.speed_mps});
    total_length_m_ += d.norm();
  }
}

void FlightPath::AddConnector(const Vector2d& p0, double course0, const Vector2d& p1,
                              double course1, const FlightLineSpec& from,
                              const FlightLineSpec& to) {
  const double r = options_.turn_radius_m;
  const double h0 = from.height_m, h1 = to.height_m;
  const Csc csc = ShortestCsc(p0, course0, p1, course1, r);
  if (!csc.valid) throw Error("flight path: no turn joins two consecutive lines");
  const double connector_length = csc.Length(r);
  // Smoothstep climb: the steepest gradient is 1.5 * dh / length.
  if (1.5 * std::abs(h1 - h0) > kMaxClimbGradient * connector_length) {
    std::ostringstream why;
    why << "flight path: the turn between two lines (" << connector_length << " m) is too short "
        << "to change height by " << std::abs(h1 - h0) << " m at a gradient of at most "
        << kMaxClimbGradient << "; lower the height change or reorder the lines";
    throw Error(why.str());
  }
  heights_.push_back(HeightPiece{total_length_m_, total_length_m_ + connector_length, h0, h1,
                                 DegToRad(options_.roll_deg + from.roll_offset_deg),
                                 DegToRad(options_.roll_deg + to.roll_offset_deg),
                                 DegToRad(options_.pitch_deg + from.pitch_offset_deg),
                                 DegToRad(options_.pitch_deg + to.pitch_offset_deg),
                                 DegToRad(from.heading_offset_deg),
                                 DegToRad(to.heading_offset_deg)});
  const int piece = static_cast<int>(heights_.size()) - 1;
  auto add_arc = [&](const Vector2d& start, double course, double turn, double angle) {
    if (angle * r < 1e-9) return;
    Segment seg;
    seg.is_arc = true;
    seg.s0 = total_length_m_;
    seg.length = angle * r;
    seg.a = start + turn * r * LeftNormal(course);  // centre
    seg.angle0 = Angle(start - seg.a);              // polar angle of the start
    seg.turn = turn;
    seg.height_piece = piece;
    segments_.push_back(seg);
    total_length_m_ += seg.length;
  };
  add_arc(p0, course0, csc.turn1, csc.arc1);
  // Start of the straight: end of the first arc.
  const Vector2d centre0 = p0 + csc.turn1 * r * LeftNormal(course0);
  const Vector2d straight_start = centre0 - csc.turn1 * r * LeftNormal(csc.straight_course);
  if (csc.straight > 1e-9) {
    Segment seg;
    seg.s0 = total_length_m_;
    seg.length = csc.straight;
    seg.a = straight_start;
    seg.angle0 = csc.straight_course;
    seg.height_piece = piece;
    segments_.push_back(seg);
    total_length_m_ += seg.length;
  }
  add_arc(straight_start + csc.straight * Dir(csc.straight_course), csc.straight_course, csc.turn2,
          csc.arc2);
}

FlightPath::Planar FlightPath::EvaluatePlanar(double s) const {
  // Binary search for the segment holding s.
  auto it = std::upper_bound(segments_.begin(), segments_.end(), s,
                             [](double value, const Segment& seg) { return value < seg.s0; });
  const Segment& seg = (it == segments_.begin()) ? segments_.front() : *(it - 1);
  // The first and last segments are lines: before and after the flight the UAV is taken to
  // continue along them (so that the INS record can start before and end after the LiDAR).
  const bool first = &seg == &segments_.front(), last = &seg == &segments_.back();
  const double ds = std::clamp(s - seg.s0, first ? -1e9 : 0.0, last ? 1e9 : seg.length);
  Planar p;
  p.line_index = seg.line_index;
  p.height_piece = seg.height_piece;
  if (!seg.is_arc) {
    p.position = seg.a + ds * Dir(seg.angle0);
    p.course_rad = seg.angle0;
    p.course_rate_radps = 0.0;
  } else {
    const double r = options_.turn_radius_m;
    const double polar = seg.angle0 + seg.turn * ds / r;
    p.position = seg.a + r * Dir(polar);
    p.course_rad = polar + seg.turn * 0.5 * kPi;
    p.course_rate_radps = seg.turn * options_.speed_mps / r;
  }
  return p;
}

void FlightPath::EvaluateHeight(const HeightPiece& piece, double s, double* h, double* dh_ds,
                                double* d2h_ds2) const {
  const double span = piece.s1 - piece.s0;
  if (span <= 0.0 || piece.h0 == piece.h1) {
    *h = piece.h0;
    *dh_ds = 0.0;
    *d2h_ds2 = 0.0;
    return;
  }
  const double u = std::clamp((s - piece.s0) / span, 0.0, 1.0);
  const double dh = piece.h1 - piece.h0;
  *h = piece.h0 + dh * u * u * (3.0 - 2.0 * u);
  *dh_ds = dh * 6.0 * u * (1.0 - u) / span;
  *d2h_ds2 = dh * (6.0 - 12.0 * u) / (span * span);
}

FlightPath::Attitude FlightPath::EvaluateAttitude(const HeightPiece& piece, double s) {
  const double span = piece.s1 - piece.s0;
  double blend = 0.0, dblend_ds = 0.0;
  if (span > 0.0) {
    const double u = std::clamp((s - piece.s0) / span, 0.0, 1.0);
    blend = u * u * (3.0 - 2.0 * u);
    dblend_ds = 6.0 * u * (1.0 - u) / span;
  }
  Attitude a;
  a.roll_rad = piece.roll0_rad + (piece.roll1_rad - piece.roll0_rad) * blend;
  a.pitch_rad = piece.pitch0_rad + (piece.pitch1_rad - piece.pitch0_rad) * blend;
  a.yaw_offset_rad = piece.yaw0_rad + (piece.yaw1_rad - piece.yaw0_rad) * blend;
  a.droll_ds = (piece.roll1_rad - piece.roll0_rad) * dblend_ds;
  a.dpitch_ds = (piece.pitch1_rad - piece.pitch0_rad) * dblend_ds;
  a.dyaw_offset_ds = (piece.yaw1_rad - piece.yaw0_rad) * dblend_ds;
  return a;
}

void FlightPath::EvaluatePose(double time_s, Eigen::Vector3d* position_local_m,
                              Eigen::Matrix3d* local_from_body) const {
  const double s = time_s * options_.speed_mps;
  const Planar p = EvaluatePlanar(s);
  double h, dh, d2h;
  EvaluateHeight(heights_[p.height_piece], s, &h, &dh, &d2h);
  *position_local_m = Eigen::Vector3d(p.position.x(), p.position.y(), h);
  const Attitude a = EvaluateAttitude(heights_[p.height_piece], s);
  const double heading = 0.5 * kPi - p.course_rad + a.yaw_offset_rad;
  *local_from_body =
      EnuFromNedRotation() * RotationZ(heading) * RotationY(a.pitch_rad) * RotationX(a.roll_rad);
}

TruePose FlightPath::Evaluate(double time_s) const {
  const double t = time_s;
  const double v = options_.speed_mps;
  const double s = t * v;
  const Planar p = EvaluatePlanar(s);
  double h, dh, d2h;
  EvaluateHeight(heights_[p.height_piece], s, &h, &dh, &d2h);
  TruePose pose;
  pose.time_s = time_s;
  pose.line_index = p.line_index;
  pose.position_local_m = Eigen::Vector3d(p.position.x(), p.position.y(), h);
  const Vector2d dir = Dir(p.course_rad);
  pose.velocity_local_mps = Eigen::Vector3d(v * dir.x(), v * dir.y(), v * dh);
  // Centripetal acceleration v * course_rate towards the left normal (signed), plus vertical.
  const Vector2d lateral = v * p.course_rate_radps * LeftNormal(p.course_rad);
  pose.acceleration_local_mps2 = Eigen::Vector3d(lateral.x(), lateral.y(), v * v * d2h);
  const Attitude a = EvaluateAttitude(heights_[p.height_piece], s);
  const double roll = a.roll_rad, pitch = a.pitch_rad;
  pose.heading_local_rad = WrapAngleRad(0.5 * kPi - p.course_rad + a.yaw_offset_rad);
  pose.heading_offset_rad = a.yaw_offset_rad;
  pose.local_from_body =
      EnuFromNedRotation() * RotationZ(pose.heading_local_rad) * RotationY(pitch) * RotationX(roll);
  // Z-Y-X Euler kinematics: body rates from the heading, pitch and roll rates.
  const double heading_rate = -p.course_rate_radps + v * a.dyaw_offset_ds;
  const double roll_rate = v * a.droll_ds, pitch_rate = v * a.dpitch_ds;
  const double sr = std::sin(roll), cr = std::cos(roll);
  const double sp = std::sin(pitch), cp = std::cos(pitch);
  pose.angular_rate_body_radps =
      Eigen::Vector3d(roll_rate - heading_rate * sp, pitch_rate * cr + heading_rate * sr * cp,
                      -pitch_rate * sr + heading_rate * cr * cp);
  return pose;
}

std::string FlightPath::BriefReport() const {
  std::ostringstream out;
  out << line_intervals_.size() << " lines, " << total_length_m_ << " m, " << duration_s()
      << " s at " << options_.speed_mps << " m/s";
  return out.str();
}

}  // namespace boresight

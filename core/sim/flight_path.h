#pragma once
// The true (noise-free) flight: straight lines flown at constant speed, joined by smooth
// turns of constant radius (the shortest of the four Dubins CSC paths), with heights blended
// between lines by a smoothstep. Evaluated analytically at any time: position, velocity,
// acceleration, attitude and angular rates, all consistent with each other.
//
// Everything is in the flight's local ENU frame (core/geometry/geodesy.h). Attitude: on each
// line the UAV holds the path's roll and pitch plus that line's offsets (a multirotor pitches
// more into a headwind and rolls into a crosswind); in the turns they blend to the next line's
// by the same smoothstep as the height. The heading follows the direction of travel, so
//   local_from_body = R_enu_from_ned * Rz(heading) * Ry(pitch) * Rx(roll)
// with heading measured in the local frame (clockwise from local north).

#include <Eigen/Core>
#include <string>
#include <vector>

namespace boresight {

struct FlightLineSpec {
  Eigen::Vector2d start_en_m = Eigen::Vector2d::Zero();  // local east/north of the start, m
  Eigen::Vector2d end_en_m = Eigen::Vector2d::Zero();    // local east/north of the end, m
  double height_m = 30.0;                                // local up (above the ground), m
  double roll_offset_deg = 0.0;   // added to FlightPathOptions::roll_deg on this line, deg
  double pitch_offset_deg = 0.0;  // added to FlightPathOptions::pitch_deg on this line, deg
  // Body heading minus the direction of travel on this line, deg (180 = flown tail first, as
  // a multirotor can; then a positive pitch offset is what leaning into the travel looks like).
  double heading_offset_deg = 0.0;
};

struct FlightPathOptions {
  double speed_mps = 5.0;       // horizontal ground speed, m/s
  double turn_radius_m = 15.0;  // radius of the turns between lines, m
  double roll_deg = 0.0;        // UAV roll held on every line (plus its offset), deg
  double pitch_deg = 0.0;       // UAV pitch held on every line (plus its offset), deg (+ nose up)
  void Check() const;
};

struct TruePose {
  double time_s = 0.0;  // since the start of the flight, s
  Eigen::Vector3d position_local_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_local_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration_local_mps2 = Eigen::Vector3d::Zero();  // kinematic (no gravity)
  Eigen::Matrix3d local_from_body = Eigen::Matrix3d::Identity();
  Eigen::Vector3d angular_rate_body_radps = Eigen::Vector3d::Zero();  // w.r.t. the local frame
  double heading_local_rad = 0.0;   // of the body, clockwise from local north
  double heading_offset_rad = 0.0;  // body heading minus the direction of travel
  int line_index = -1;              // index of the line being flown, -1 in a turn
};

struct LineInterval {
  int line_index = 0;
  double start_s = 0.0;  // flight time at the start of the line, s
  double end_s = 0.0;
};

class FlightPath {
 public:
  // Throws Error for bad options, fewer than one line, a line shorter than 1 m, or a line whose
  // roll or pitch (path value plus offset) is not within 45 deg.
  FlightPath(const std::vector<FlightLineSpec>& lines, const FlightPathOptions& options);

  double duration_s() const { return total_length_m_ / options_.speed_mps; }
  const std::vector<LineInterval>& line_intervals() const { return line_intervals_; }

  // Full state at time t; outside [0, duration_s()] the UAV continues straight along the first
  // (before) or last (after) line.
  TruePose Evaluate(double time_s) const;
  // Position and attitude only (the per-firing hot path).
  void EvaluatePose(double time_s, Eigen::Vector3d* position_local_m,
                    Eigen::Matrix3d* local_from_body) const;

  std::string BriefReport() const;

 private:
  struct Segment {
    bool is_arc = false;
    double s0 = 0.0;      // arc length at the start, m
    double length = 0.0;  // m
    Eigen::Vector2d a;    // straight: start point; arc: centre
    double angle0 = 0.0;  // straight: direction (ccw from east); arc: polar angle of the start
    double turn = 0.0;    // arc: +1 left (ccw), -1 right (cw)
    int height_piece = 0;
    int line_index = -1;
  };
  // Height and attitude over one line (constant) or one connector (smoothstep blend).
  struct HeightPiece {
    double s0, s1, h0, h1;
    double roll0_rad, roll1_rad, pitch0_rad, pitch1_rad;
    double yaw0_rad = 0.0, yaw1_rad = 0.0;  // body heading minus course (heading_offset_deg)
  };
  struct Planar {
    Eigen::Vector2d position;
    double course_rad;  // direction of travel, ccw from east
    double course_rate_radps;
    int line_index;
    int height_piece;
  };
  Planar EvaluatePlanar(double s) const;
  void EvaluateHeight(const HeightPiece& piece, double s, double* h, double* dh_ds,
                      double* d2h_ds2) const;
  // Roll and pitch (rad) at arc length s and their derivatives along the path (rad/m).
  struct Attitude {
    double roll_rad, pitch_rad, yaw_offset_rad;
    double droll_ds, dpitch_ds, dyaw_offset_ds;  // per metre along the path
  };
  static Attitude EvaluateAttitude(const HeightPiece& piece, double s);
  void AddConnector(const Eigen::Vector2d& p0, double course0, const Eigen::Vector2d& p1,
                    double course1, const FlightLineSpec& from, const FlightLineSpec& to);

  FlightPathOptions options_;
  std::vector<Segment> segments_;
  std::vector<HeightPiece> heights_;
  std::vector<LineInterval> line_intervals_;
  double total_length_m_ = 0.0;
};

}  // namespace boresight

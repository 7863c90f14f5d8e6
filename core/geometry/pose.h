#pragma once
// Frames, rotations and rigid transforms: the project's public convention, written once.
//
// Frames
//   lidar : the sensor's own frame. Velodyne: x right, y forward, z up; azimuth clockwise
//           from +y seen from above.
//   body  : the INS body frame: x forward, y right, z down.
//   nav   : the local-level navigation frame at the current position: NED (north, east, down).
//   local : the flight's local tangent frame, ENU (east, north, up), fixed at one origin
//           (core/geometry/geodesy.h). All georeferencing is done here, in double precision.
//
// Transforms are named target_from_source and act on points:
//   x_in_target = target_from_source.rotation * x_in_source + target_from_source.translation
//
// Attitude (INS): R_nav_from_body = Rz(heading) * Ry(pitch) * Rx(roll)   (aerospace Z-Y-X).
//
// Extrinsics (what boresight calibrates) are body_from_lidar:
//   p_body = R_body_from_lidar * p_lidar + lever_arm_body
// reported as roll/pitch/yaw in degrees with the same Z-Y-X convention
// (R_body_from_lidar = Rz(yaw) * Ry(pitch) * Rx(roll)), the quaternion (w, x, y, z), and the
// lever arm x, y, z in metres in the body frame.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace boresight {

// Rz(yaw) * Ry(pitch) * Rx(roll); angles in radians.
Eigen::Matrix3d RotationFromRollPitchYaw(double roll_rad, double pitch_rad, double yaw_rad);

// Inverse of RotationFromRollPitchYaw: (roll, pitch, yaw) in radians, roll and yaw in
// (-pi, pi], pitch in [-pi/2, pi/2]. At pitch = +-90 deg (gimbal lock) roll is set to 0 and
// yaw carries the whole rotation about the vertical.
Eigen::Vector3d RollPitchYawFromRotation(const Eigen::Matrix3d& rotation);

// Elementary rotations (radians), right-handed, active: rotate vectors by +angle.
Eigen::Matrix3d RotationX(double angle_rad);
Eigen::Matrix3d RotationY(double angle_rad);
Eigen::Matrix3d RotationZ(double angle_rad);

// Angle of the rotation that takes a to b, radians, in [0, pi].
double RotationAngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

// Wraps an angle to (-pi, pi].
double WrapAngleRad(double angle_rad);

constexpr double kPi = 3.14159265358979323846;
constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }
constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }

// A rigid transform target_from_source (see the convention above).
struct Rigid3d {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  static Rigid3d Identity() { return Rigid3d(); }
  Eigen::Vector3d operator*(const Eigen::Vector3d& x_in_source) const {
    return rotation * x_in_source + translation;
  }
  // (a_from_b * b_from_c) = a_from_c
  Rigid3d operator*(const Rigid3d& b_from_c) const {
    return Rigid3d{rotation * b_from_c.rotation, rotation * b_from_c.translation + translation};
  }
  Rigid3d Inverse() const {
    const Eigen::Matrix3d r_inv = rotation.transpose();
    return Rigid3d{r_inv, -(r_inv * translation)};
  }
};

// A pose with its rotation also as a unit quaternion (either sign). A trajectory's
// interpolation makes the quaternion first, and a line cloud stores one per point (converting
// the matrix back had been the largest cost of making a posed point).
struct PoseWithQuaternion {
  Rigid3d pose;
  Eigen::Quaterniond rotation_quaternion = Eigen::Quaterniond::Identity();

  PoseWithQuaternion() = default;
  // The quaternion from the matrix (Eigen's conversion).
  PoseWithQuaternion(const Rigid3d& p)  // NOLINT: implicit by design
      : pose(p), rotation_quaternion(p.rotation) {}
  PoseWithQuaternion(const Rigid3d& p, const Eigen::Quaterniond& q)
      : pose(p), rotation_quaternion(q) {}
};

// Attitude of the INS body in the NED frame at its position: R_nav_from_body.
Eigen::Matrix3d NavFromBodyRotation(double roll_rad, double pitch_rad, double heading_rad);

// The six calibrated numbers, in the units users read and write.
struct Extrinsics {
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double yaw_deg = 0.0;
  double x_m = 0.0;  // lever arm, body frame
  double y_m = 0.0;
  double z_m = 0.0;

  Rigid3d ToBodyFromLidar() const;
  static Extrinsics FromBodyFromLidar(const Rigid3d& body_from_lidar);
  // (w, x, y, z) of R_body_from_lidar, w >= 0.
  Eigen::Vector4d QuaternionWxyz() const;
  // In the fixed order roll, pitch, yaw, x, y, z.
  double operator[](int i) const;
  double& operator[](int i);
  static const char* ParameterName(int i);  // "roll_deg", ..., "z_m"
};

// Sanity limits on initial extrinsics (a tape-measured UAV mounting): a lever-arm component
// beyond 10 m or an angle outside +-360 deg is a typo (e.g. 1e6 for 0.1), not a mounting.
constexpr double kMaxInitialLeverArmM = 10.0;
constexpr double kMaxInitialAngleDeg = 360.0;
// Empty when `value` is a plausible initial value of parameter i (Extrinsics order), else
// what is wrong with it, e.g. "1e+06 m is beyond the +-10 m a lever arm can be".
std::string InitialExtrinsicProblem(int i, double value);

}  // namespace boresight

#include "core/geometry/pose.h"

#include <cassert>
#include <cmath>
#include <sstream>

namespace boresight {

Eigen::Matrix3d RotationX(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d RotationY(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d RotationZ(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Eigen::Matrix3d RotationFromRollPitchYaw(double roll_rad, double pitch_rad, double yaw_rad) {
  return RotationZ(yaw_rad) * RotationY(pitch_rad) * RotationX(roll_rad);
}

Eigen::Vector3d RollPitchYawFromRotation(const Eigen::Matrix3d& r) {
  // r = Rz(y) Ry(p) Rx(r): r(2,0) = -sin(p), r(2,1) = cos(p) sin(r), r(2,2) = cos(p) cos(r),
  // r(1,0) = sin(y) cos(p), r(0,0) = cos(y) cos(p).

  const double cos_pitch = std::hypot(r(2, 1), r(2, 2));
  double roll, yaw;
  if (cos_pitch > 1e-9) {
    roll = std::atan2(r(2, 1), r(2, 2));
    yaw = std::atan2(r(1, 0), r(0, 0));
  } else {  // gimbal lock: only yaw -/+ roll is defined; put it all in yaw.
    roll = 0.0;
    yaw = std::atan2(-r(0, 1), r(1, 1));
  }
  // Use atan2 for pitch as well for accuracy near +-90 deg.
  const double pitch_precise = std::atan2(-r(2, 0), cos_pitch);

  return Eigen::Vector3d(WrapAngleRad(roll), pitch_precise, WrapAngleRad(yaw));
}

double RotationAngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

double WrapAngleRad(double a) {
  a = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

Eigen::Matrix3d NavFromBodyRotation(double roll_rad, double pitch_rad, double heading_rad) {
  return RotationFromRollPitchYaw(roll_rad, pitch_rad, heading_rad);
}

Rigid3d Extrinsics::ToBodyFromLidar() const {
  return Rigid3d{
      RotationFromRollPitchYaw(DegToRad(roll_deg), DegToRad(pitch_deg), DegToRad(yaw_deg)),
      Eigen::Vector3d(x_m, y_m, z_m)};
}

Extrinsics Extrinsics::FromBodyFromLidar(const Rigid3d& body_from_lidar) {
  const Eigen::Vector3d rpy = RollPitchYawFromRotation(body_from_lidar.rotation);
  Extrinsics e;
  e.roll_deg = RadToDeg(rpy.x());
  e.pitch_deg = RadToDeg(rpy.y());
  e.yaw_deg = RadToDeg(rpy.z());
  e.x_m = body_from_lidar.translation.x();
  e.y_m = body_from_lidar.translation.y();
  e.z_m = body_from_lidar.translation.z();
  return e;
}

Eigen::Vector4d Extrinsics::QuaternionWxyz() const {
  Eigen::Quaterniond q(ToBodyFromLidar().rotation);
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
}

double Extrinsics::operator[](int i) const { return const_cast<Extrinsics&>(*this)[i]; }

double& Extrinsics::operator[](int i) {
  assert(i >= 0 && i < 6);
  switch (i) {
    case 0:
      return roll_deg;
    case 1:
      return pitch_deg;
    case 2:
      return yaw_deg;
    case 3:
      return x_m;
    case 4:
      return y_m;
    default:
      return z_m;
  }
}

const char* Extrinsics::ParameterName(int i) {
  static const char* kNames[6] = {"roll_deg", "pitch_deg", "yaw_deg", "x_m", "y_m", "z_m"};
  assert(i >= 0 && i < 6);
  return kNames[i];
}

std::string InitialExtrinsicProblem(int i, double value) {
  std::ostringstream problem;
  if (!std::isfinite(value)) {
    problem << "must be finite, got " << value;
  } else if (i < 3 && std::abs(value) > kMaxInitialAngleDeg) {
    problem << value << " deg is outside +-" << kMaxInitialAngleDeg << " deg";
  } else if (i >= 3 && std::abs(value) > kMaxInitialLeverArmM) {
    problem << value << " m is beyond the +-" << kMaxInitialLeverArmM
            << " m a lever arm on a survey drone can be (a typo?)";
  }
  return problem.str();
}

}  // namespace boresight

#include <random>

#include <gtest/gtest.h>

#include "core/geometry/pose.h"

namespace boresight {
namespace {

constexpr double kAngleTolRad = 1e-12;

TEST(RotationTest, ElementaryRotationsFollowTheRightHandRule) {
  // A positive heading turns the nose (body x) from north toward east (NED y).
  const Eigen::Vector3d nose_in_nav = NavFromBodyRotation(0, 0, DegToRad(90)) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR((nose_in_nav - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-15);
  // A positive pitch raises the nose: body x gets a negative down component.
  const Eigen::Vector3d pitched = NavFromBodyRotation(0, DegToRad(10), 0) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(pitched.z(), -std::sin(DegToRad(10)), 1e-15);
  // A positive roll drops the right wing: body y gets a positive down component.
  const Eigen::Vector3d rolled = NavFromBodyRotation(DegToRad(10), 0, 0) * Eigen::Vector3d::UnitY();
  EXPECT_NEAR(rolled.z(), std::sin(DegToRad(10)), 1e-15);
}

TEST(RotationTest, ComposesZYX) {
  const double r = 0.1, p = -0.2, y = 2.5;
  const Eigen::Matrix3d expected = RotationZ(y) * RotationY(p) * RotationX(r);
  EXPECT_LT((RotationFromRollPitchYaw(r, p, y) - expected).norm(), 1e-15);
}

TEST(RotationTest, RollPitchYawRoundTripOverRandomAngles) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::uniform_real_distribution<double> pitch(-kPi / 2 + 1e-6, kPi / 2 - 1e-6);
  for (int i = 0; i < 10000; ++i) {
    const Eigen::Vector3d rpy(angle(rng), pitch(rng), angle(rng));
    const Eigen::Vector3d back = RollPitchYawFromRotation(RotationFromRollPitchYaw(rpy.x(), rpy.y(), rpy.z()));
    EXPECT_NEAR(WrapAngleRad(back.x() - rpy.x()), 0.0, 1e-9) << i;
    EXPECT_NEAR(back.y() - rpy.y(), 0.0, 1e-9) << i;
    EXPECT_NEAR(WrapAngleRad(back.z() - rpy.z()), 0.0, 1e-9) << i;
  }
}

TEST(RotationTest, GimbalLockStillReproducesTheRotation) {
  const Eigen::Matrix3d r = RotationFromRollPitchYaw(0.3, kPi / 2, -0.4);
  const Eigen::Vector3d rpy = RollPitchYawFromRotation(r);
  EXPECT_LT(RotationAngleBetween(r, RotationFromRollPitchYaw(rpy.x(), rpy.y(), rpy.z())), 1e-7);
}

TEST(RotationTest, WrapsAngles) {
  EXPECT_NEAR(WrapAngleRad(3 * kPi), kPi, kAngleTolRad);
  EXPECT_NEAR(WrapAngleRad(-kPi), kPi, kAngleTolRad);
  EXPECT_NEAR(WrapAngleRad(DegToRad(350)), DegToRad(-10), kAngleTolRad);
}

TEST(Rigid3dTest, ComposesAndInverts) {
  const Rigid3d a_from_b{RotationFromRollPitchYaw(0.1, 0.2, 0.3), Eigen::Vector3d(1, 2, 3)};
  const Rigid3d b_from_c{RotationFromRollPitchYaw(-0.5, 0.1, 1.3), Eigen::Vector3d(-4, 0.5, 9)};
  const Eigen::Vector3d x_in_c(0.7, -1.1, 2.2);
  EXPECT_LT(((a_from_b * b_from_c) * x_in_c - a_from_b * (b_from_c * x_in_c)).norm(), 1e-12);
  EXPECT_LT((a_from_b.Inverse() * (a_from_b * x_in_c) - x_in_c).norm(), 1e-12);
}

// The georeferencing chain of the measurement equation, with the thesis's extrinsics:
// p_nav = R_nav_from_body * (lever_arm + R_body_from_lidar * p_lidar), checked by hand.
TEST(ExtrinsicsTest, BodyFromLidarFollowsTheConvention) {
  Extrinsics e;
  e.yaw_deg = 90;  // lidar x -> body y
  e.x_m = 0.05;
  e.y_m = 0.10;
  e.z_m = 0.30;
  const Eigen::Vector3d p_body = e.ToBodyFromLidar() * Eigen::Vector3d(1, 0, 0);
  EXPECT_NEAR((p_body - Eigen::Vector3d(0.05, 1.10, 0.30)).norm(), 0.0, 1e-15);
}

TEST(ExtrinsicsTest, RoundTripsThroughRigidAndQuaternion) {
  Extrinsics e;
  e.roll_deg = 5; e.pitch_deg = 77; e.yaw_deg = 95;
  e.x_m = 0.05; e.y_m = 0.10; e.z_m = 0.30;
  const Extrinsics back = Extrinsics::FromBodyFromLidar(e.ToBodyFromLidar());
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(back[i], e[i], 1e-10) << Extrinsics::ParameterName(i);
  const Eigen::Vector4d q = e.QuaternionWxyz();
  EXPECT_GE(q[0], 0.0);
  const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
  EXPECT_LT(RotationAngleBetween(quat.toRotationMatrix(), e.ToBodyFromLidar().rotation), 1e-12);
}

}  // namespace
}  // namespace boresight

#include "core/nav/trajectory.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/nav/sbet.h"
#include "core/util/error.h"

namespace boresight {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const Geodetic kOrigin{DegToRad(41.18), DegToRad(-8.6), 150.0};

NavRecord Record(double t, double roll_deg, double pitch_deg, double heading_deg,
                 double north_m = 0.0) {
  NavRecord r;
  r.time_gps_sow = t;
  r.position = kOrigin;
  r.position.latitude_rad += north_m / 6.37e6;
  r.roll_rad = DegToRad(roll_deg);
  r.pitch_rad = DegToRad(pitch_deg);
  r.heading_rad = DegToRad(heading_deg);
  return r;
}

// Records 1 s apart are interpolated across.
TrajectoryOptions OneSecondGaps() {
  TrajectoryOptions options;
  options.max_gap_s = 1.0;
  return options;
}

// Heading of local_from_body as the INS would report it at the pose's own position.
double HeadingDegAt(const Trajectory& trajectory, const Rigid3d& local_from_body) {
  const Geodetic where = trajectory.frame().GeodeticFromLocal(local_from_body.translation);
  const Eigen::Matrix3d nav_from_body =
      trajectory.frame().LocalFromNavRotation(where.latitude_rad, where.longitude_rad).transpose() *
      local_from_body.rotation;
  return RadToDeg(RollPitchYawFromRotation(nav_from_body).z());
}

TEST(TrajectoryTest, ExactAtRecords) {
  const std::vector<NavRecord> records = {Record(10.0, 1, 2, 30, 0), Record(10.5, -3, 4, 35, 20),
                                          Record(11.0, 2, -1, 33, 45)};
  const Trajectory trajectory(records, "test.out", LocalTangentFrame(kOrigin));
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Rigid3d expected = trajectory.frame().LocalFromBody(
        records[i].position,
        NavFromBodyRotation(records[i].roll_rad, records[i].pitch_rad, records[i].heading_rad));
    const Rigid3d at = trajectory.LocalFromBodyAt(records[i].time_gps_sow);
    EXPECT_EQ(at.rotation, expected.rotation) << i;
    EXPECT_EQ(at.translation, expected.translation) << i;
    Trajectory::Cursor cursor(trajectory);
    EXPECT_EQ(cursor.LocalFromBodyAt(records[i].time_gps_sow).rotation, expected.rotation);
  }
  EXPECT_DOUBLE_EQ(trajectory.start_time(), 10.0);
  EXPECT_DOUBLE_EQ(trajectory.end_time(), 11.0);
  EXPECT_TRUE(trajectory.Contains(10.0));
  EXPECT_TRUE(trajectory.Contains(11.0));
  EXPECT_FALSE(trajectory.Contains(11.0 + 1e-9));
  EXPECT_DOUBLE_EQ(trajectory.heading_rad(1), DegToRad(35));
  EXPECT_DOUBLE_EQ(trajectory.height_m(2), 150.0);
}

TEST(TrajectoryTest, MidpointIsSlerpAndPositionIsLinear) {
  const std::vector<NavRecord> records = {Record(0.0, 10, 5, 0, 0), Record(1.0, -20, 15, 90, 100)};
  const Trajectory trajectory(records, "test.out", LocalTangentFrame(kOrigin), OneSecondGaps());
  const Eigen::Quaterniond q0(trajectory.local_from_body(0).rotation);
  const Eigen::Quaterniond q1(trajectory.local_from_body(1).rotation);
  for (double s : {0.25, 0.5, 0.9}) {
    const Rigid3d at = trajectory.LocalFromBodyAt(s);
    const Eigen::Matrix3d expected = q0.slerp(s, q1).toRotationMatrix();
    EXPECT_LT(RotationAngleBetween(at.rotation, expected), 1e-12) << s;
    // Constant angular velocity: the angle from the start grows linearly.
    const double total = RotationAngleBetween(q0.toRotationMatrix(), q1.toRotationMatrix());
    EXPECT_NEAR(RotationAngleBetween(q0.toRotationMatrix(), at.rotation), s * total, 1e-12);
    const Eigen::Vector3d expected_position =
        (1 - s) * trajectory.position_in_local_m(0) + s * trajectory.position_in_local_m(1);
    EXPECT_LT((at.translation - expected_position).norm(), 1e-9) << s;
    EXPECT_NEAR((at.rotation.transpose() * at.rotation - Eigen::Matrix3d::Identity()).norm(), 0,
                1e-14);
  }
}

TEST(TrajectoryTest, InterpolatesAcrossHeadingWrap) {
  const std::vector<NavRecord> records = {Record(0.0, 0, 0, 179), Record(1.0, 0, 0, -179)};
  const Trajectory trajectory(records, "wrap.out", LocalTangentFrame(kOrigin), OneSecondGaps());
  EXPECT_NEAR(std::abs(HeadingDegAt(trajectory, trajectory.LocalFromBodyAt(0.5))), 180.0, 1e-9);
  EXPECT_NEAR(HeadingDegAt(trajectory, trajectory.LocalFromBodyAt(0.25)), 179.5, 1e-9);
  EXPECT_NEAR(HeadingDegAt(trajectory, trajectory.LocalFromBodyAt(0.75)), -179.5, 1e-9);
  // The rotation between neighbours is 2 deg, not 358 deg.
  EXPECT_NEAR(RadToDeg(RotationAngleBetween(trajectory.local_from_body(0).rotation,
                                            trajectory.LocalFromBodyAt(0.5).rotation)),
              1.0, 1e-9);
}

TEST(TrajectoryTest, OutsideSpanIsAClearError) {
  const Trajectory trajectory({Record(100.0, 0, 0, 0), Record(101.0, 0, 0, 10)}, "flight/sbet.out");
  for (double t : {99.5, 101.25}) {
    try {
      trajectory.LocalFromBodyAt(t);
      FAIL() << "no error at " << t;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), AllOf(HasSubstr("flight/sbet.out"),
                                  HasSubstr(t < 100 ? "99.500000" : "101.250000"),
                                  HasSubstr("[100.000000, 101.000000]")));
    }
    Trajectory::Cursor cursor(trajectory);
    EXPECT_THROW(cursor.LocalFromBodyAt(t), Error);
  }
  EXPECT_THROW(trajectory.LocalFromBodyAt(std::nan("")), Error);
  EXPECT_THROW(Trajectory().LocalFromBodyAt(0.0), Error);
}

TEST(TrajectoryTest, GapsAreNotInterpolated) {
  std::vector<NavRecord> records;
  for (int i = 0; i <= 100; ++i) records.push_back(Record(0.01 * i, 0, 0, 10, 0.1 * i));
  for (int i = 0; i <= 100; ++i) records.push_back(Record(3.0 + 0.01 * i, 0, 0, 10, 30 + 0.1 * i));
  const Trajectory trajectory(records, "gappy.out");
  ASSERT_EQ(trajectory.gaps().size(), 1u);
  EXPECT_DOUBLE_EQ(trajectory.gaps()[0].first, 1.0);
  EXPECT_DOUBLE_EQ(trajectory.gaps()[0].second, 3.0);
  EXPECT_TRUE(trajectory.Contains(1.0));
  EXPECT_FALSE(trajectory.Contains(2.0));
  EXPECT_TRUE(trajectory.Contains(3.0));
  EXPECT_TRUE(trajectory.Contains(0.5));
  EXPECT_TRUE(trajectory.Contains(3.5));
  EXPECT_NO_THROW(trajectory.LocalFromBodyAt(1.0));
  EXPECT_NO_THROW(trajectory.LocalFromBodyAt(3.0));
  try {
    trajectory.LocalFromBodyAt(2.0);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("gappy.out"), HasSubstr("2.000000"), HasSubstr("2 s gap"),
                                HasSubstr("max_gap_s")));
  }
  Trajectory::Cursor cursor(trajectory);
  EXPECT_NO_THROW(cursor.LocalFromBodyAt(0.99));
  EXPECT_THROW(cursor.LocalFromBodyAt(1.5), Error);
  EXPECT_NO_THROW(cursor.LocalFromBodyAt(3.01));
  EXPECT_THAT(trajectory.BriefReport(), HasSubstr("1 gap(s)"));

  TrajectoryOptions lenient;
  lenient.max_gap_s = 5.0;
  const Trajectory bridged(records, "gappy.out", lenient);
  EXPECT_TRUE(bridged.gaps().empty());
  EXPECT_TRUE(bridged.Contains(2.0));
  EXPECT_NO_THROW(bridged.LocalFromBodyAt(2.0));
  lenient.max_gap_s = 0.0;
  EXPECT_THROW(Trajectory(records, "gappy.out", lenient), Error);
}

TEST(TrajectoryTest, RejectsTooFewOrUnorderedRecords) {
  EXPECT_THROW(Trajectory({Record(1.0, 0, 0, 0)}, "one.out"), Error);
  try {
    Trajectory({Record(1.0, 0, 0, 0), Record(1.0, 0, 0, 0)}, "twice.out");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("twice.out"), HasSubstr("record 1")));
  }
}

TEST(TrajectoryTest, DefaultOriginIsTheCentre) {
  const std::vector<NavRecord> records = {Record(0.0, 0, 0, 0, 0), Record(1.0, 0, 0, 0, 1000)};
  const Trajectory centred(records, "c.out");
  // Records 1000 m apart (to 0.2 %): the origin lies half-way.
  EXPECT_NEAR(centred.position_in_local_m(0).y(), -500.0, 2.0);
  EXPECT_NEAR(centred.position_in_local_m(0).y(), -centred.position_in_local_m(1).y(), 1e-3);
  const Trajectory first(records, "f.out", TrajectoryOrigin::kFirstRecord);
  EXPECT_LT(first.position_in_local_m(0).norm(), 1e-6);
}

TEST(TrajectoryTest, CentreAcrossTheAntimeridian) {
  NavRecord a = Record(0.0, 0, 0, 90), b = Record(0.1, 0, 0, 90);
  a.position.longitude_rad = DegToRad(179.999);
  b.position.longitude_rad = DegToRad(-179.997);
  const Geodetic centre = Trajectory::CentreOf({a, b});
  // Half-way between 179.999 E and 179.997 W: 180.001 E = 179.999 W.
  EXPECT_NEAR(RadToDeg(centre.longitude_rad), -179.999, 1e-9);
  const Trajectory trajectory({a, b}, "antimeridian.out");
  EXPECT_LT(trajectory.position_in_local_m(0).norm(), 200.0);
  EXPECT_NEAR(trajectory.position_in_local_m(1).x() - trajectory.position_in_local_m(0).x(),
              DegToRad(0.004) * 6.39e6 * std::cos(kOrigin.latitude_rad), 2.0);
}

// `count` records `dt_s` apart with random roll and pitch (within +-tilt_deg) and heading,
// moving `step_m` per record.
std::vector<NavRecord> RandomRecords(std::mt19937* rng, int count, double dt_s, double tilt_deg,
                                     double step_m) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<NavRecord> records;
  for (int i = 0; i < count; ++i) {
    records.push_back(
        Record(dt_s * i, tilt_deg * u(*rng), tilt_deg * u(*rng), 180 * u(*rng), step_m * i));
  }
  return records;
}

TEST(TrajectoryTest, CursorMatchesRandomAccess) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Trajectory trajectory(RandomRecords(&rng, 500, 0.01, 10, 0.5), "random.out");
  Trajectory::Cursor cursor(trajectory);
  std::uniform_real_distribution<double> when(trajectory.start_time(), trajectory.end_time());
  double t = trajectory.start_time();
  for (int i = 0; i < 20000; ++i) {
    // Mostly small forward steps, sometimes a jump anywhere (also backwards).
    t = (i % 97 == 0) ? when(rng) : std::min(t + 0.0004 * (1 + u(rng)), trajectory.end_time());
    const Rigid3d a = cursor.LocalFromBodyAt(t);
    const Rigid3d b = trajectory.LocalFromBodyAt(t);
    ASSERT_EQ(a.rotation, b.rotation) << t;
    ASSERT_EQ(a.translation, b.translation) << t;
  }
}

// The quaternion-only query gives the bits of the full one's quaternion and translation,
// between records and at them.
TEST(TrajectoryTest, QuaternionPoseMatchesTheFullPose) {
  std::mt19937 rng(5);
  const std::vector<NavRecord> records = RandomRecords(&rng, 300, 0.005, 20, 0.2);
  const Trajectory trajectory(records, "random.out");
  Trajectory::Cursor full(trajectory), quaternion_only(trajectory);
  std::uniform_real_distribution<double> when(trajectory.start_time(), trajectory.end_time());
  for (int i = 0; i < 5000; ++i) {
    const double t = (i % 7 == 0)
                         ? records[static_cast<std::size_t>(i) % records.size()].time_gps_sow
                         : when(rng);
    const PoseWithQuaternion a = full.LocalPoseAt(t);
    const QuaternionPose b = quaternion_only.LocalQuaternionPoseAt(t);
    ASSERT_EQ(a.rotation_quaternion.coeffs(), b.rotation.coeffs()) << t;
    ASSERT_EQ(a.pose.translation, b.translation_m) << t;
  }
  EXPECT_THROW(quaternion_only.LocalQuaternionPoseAt(trajectory.end_time() + 1.0), Error);
}

// Irregular record times (bursts and a long gap) exercise the search index's slow paths.
TEST(TrajectoryTest, IntervalSearchWithIrregularTimes) {
  std::mt19937 rng(11);
  std::exponential_distribution<double> gap(1.0);
  std::vector<NavRecord> records;
  double t = 50.0;
  for (int i = 0; i < 3000; ++i) {
    t += (i == 1500) ? 40.0 : 1e-3 * gap(rng) * ((i / 100) % 2 ? 0.01 : 1.0);
    records.push_back(Record(t, 0, 0, 0.01 * i));
  }
  const Trajectory trajectory(records, "irregular.out");
  std::vector<double> times;
  for (const NavRecord& r : records) times.push_back(r.time_gps_sow);
  std::uniform_real_distribution<double> when(trajectory.start_time(), trajectory.end_time());
  for (int i = 0; i < 20000; ++i) {
    const double q = (i % 10 == 0) ? times[static_cast<std::size_t>(i) % times.size()] : when(rng);
    const std::size_t j =
        static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), q) - times.begin());
    const std::size_t expected = std::min(j - 1, times.size() - 2);
    ASSERT_EQ(trajectory.IntervalAt(q), expected) << q;
  }
  EXPECT_EQ(trajectory.IntervalAt(trajectory.end_time()), times.size() - 2);
  EXPECT_EQ(trajectory.IntervalAt(trajectory.start_time()), 0u);
}

// On the real 200 Hz SBET: the motion of the interpolated positions agrees with the
// recorded velocity rotated into the local frame.
TEST(TrajectoryTest, LeewardVelocityConsistency) {
  const std::string path = std::string(BORESIGHT_REAL_DATA_DIR) + "/leeward-aerial/sbet.out";
  const Trajectory trajectory(ReadSbet(path), path);
  EXPECT_EQ(trajectory.size(), 200u);
  for (std::size_t i = 10; i < 190; i += 20) {
    const double t = trajectory.time(i);
    const Eigen::Vector3d velocity_local = (trajectory.LocalFromBodyAt(t + 0.0125).translation -
                                            trajectory.LocalFromBodyAt(t - 0.0125).translation) /
                                           0.025;
    const NavRecord& r = trajectory.record(i);
    const Eigen::Vector3d expected =
        trajectory.frame().LocalFromNavRotation(r.position.latitude_rad, r.position.longitude_rad) *
        r.velocity_ned_mps;
    EXPECT_LT((velocity_local - expected).norm(), 0.2) << i;
  }
  EXPECT_THAT(trajectory.BriefReport(), HasSubstr("200 records"));
}

}  // namespace
}  // namespace boresight

namespace boresight {
namespace {

// North at 5 m/s, heading turning at 10 deg/s: the motion comes from the records' velocities
// and rates when they have them, else from differences of the poses; both agree. An export
// with velocities but no rates (a POSPac or Inertial Explorer text) takes the rates from the
// poses rather than reading them as zero.
TEST(TrajectoryMotionTest, VelocityAndRateFromRecordsOrFromPoses) {
  std::vector<NavRecord> with, without, velocity_only;
  for (int i = 0; i <= 400; ++i) {
    const double t = 100.0 + i * 0.005;
    NavRecord r = Record(t, 0.0, 0.0, 10.0 * (t - 100.0), 5.0 * (t - 100.0));
    without.push_back(r);
    r.velocity_ned_mps = Eigen::Vector3d(5.0, 0.0, 0.0);
    velocity_only.push_back(r);
    r.angular_rate_body_radps = Eigen::Vector3d(0.0, 0.0, DegToRad(10.0));
    with.push_back(r);
  }
  const Trajectory recorded(with, "with.out", LocalTangentFrame(kOrigin));
  const Trajectory derived(without, "without.out", LocalTangentFrame(kOrigin));
  const Trajectory partly(velocity_only, "velocity_only.txt", LocalTangentFrame(kOrigin));
  EXPECT_TRUE(recorded.has_recorded_motion());
  EXPECT_FALSE(derived.has_recorded_motion());
  EXPECT_TRUE(partly.has_recorded_motion());
  for (const Trajectory* t : {&recorded, &derived, &partly}) {
    const Trajectory::Motion m = t->MotionAt(101.0);
    // Local frame: east, north, up (Record() places the north offset on a 6370 km sphere,
    // 0.1 % from the ellipsoid's meridian radius here).
    EXPECT_NEAR(m.velocity_local_mps.x(), 0.0, 1e-3);
    EXPECT_NEAR(m.velocity_local_mps.y(), 5.0, 1e-2);
    EXPECT_NEAR(m.velocity_local_mps.z(), 0.0, 1e-3);
    // Body z is down: turning clockwise seen from above is +z.
    EXPECT_NEAR(m.angular_rate_body_radps.z(), DegToRad(10.0), 1e-4);
    EXPECT_NEAR(m.angular_rate_body_radps.head<2>().norm(), 0.0, 1e-4);
  }
  EXPECT_THROW(recorded.MotionAt(99.0), Error);
}

}  // namespace
}  // namespace boresight

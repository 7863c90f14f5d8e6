#pragma once
// Applanix SBET ("Smoothed Best Estimate of Trajectory", usually `sbet_*.out`) files.
//
// Layout: no header; each record is 17 little-endian IEEE-754 doubles (136 bytes):
//    0 time        GPS seconds of week, s
//    1 latitude    WGS 84, rad
//    2 longitude   WGS 84, rad
//    3 altitude    ellipsoidal height, m
//    4 x velocity  wander frame, m/s
//    5 y velocity  wander frame, m/s
//    6 z velocity  wander frame, m/s
//    7 roll        rad
//    8 pitch       rad
//    9 platform heading   rad, measured in the wander frame
//   10 wander angle       rad
//   11-13 x, y, z body acceleration, m/s^2
//   14-16 x, y, z body angular rate, rad/s
//
// Wander-angle convention (alpha = field 10):
//   true heading = platform heading - alpha
//   The wander frame is local-level: its x axis points at azimuth -alpha (alpha counted
//   counter-clockwise from north, seen from above), y is 90 deg counter-clockwise from x
//   (west when alpha = 0) and z is up. Hence
//     v_north =  vx cos(alpha) - vy sin(alpha)
//     v_east  = -vx sin(alpha) - vy cos(alpha)
//     v_down  = -vz
// Sources: the NAVO/PFM "FilePOSOutput.h" description of the POS/SBET record
// ("true_heading = platform_heading - wander_angle"), and the real Applanix SBET of the
// leeward sample (tests/core/nav/sbet_test.cc): the azimuth of the velocity measured from
// the positions (finite differences, 200 Hz) equals atan2(-vy, vx) - alpha to 0.002 deg
// over the whole second (alpha = 1.0216 deg there), and vz matches the climb rate with the
// sign of "up". NavRecord holds the true heading and NED velocities; it keeps the raw wander
// angle for reference. The writer writes wander 0, so its platform heading is the true
// heading and its (vx, vy, vz) = (north, -east, -down).
//
// Readers validate every record: a partial last record, times that do not strictly
// increase, NaN/infinite values, latitudes outside [-pi/2, pi/2] and empty files throw
// boresight::Error naming the file, the byte offset and the problem.

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "core/nav/nav_record.h"

namespace boresight {

constexpr int kSbetFieldsPerRecord = 17;
constexpr std::uint64_t kSbetRecordBytes = 136;

// Decodes one raw record (17 doubles in file order) into a NavRecord (true heading, NED
// velocity). Pure conversion, no validation.
NavRecord NavRecordFromSbetFields(const double fields[kSbetFieldsPerRecord]);
// Encodes a NavRecord with wander angle 0 (see above).
void SbetFieldsFromNavRecord(const NavRecord& record, double fields[kSbetFieldsPerRecord]);

// Streaming reader: holds one block of records in memory, not the file.
class SbetReader {
 public:
  // Opens and checks the file size (empty file, partial last record). Throws Error.
  explicit SbetReader(const std::string& path);
  ~SbetReader();
  SbetReader(const SbetReader&) = delete;
  SbetReader& operator=(const SbetReader&) = delete;

  // Reads the next record into *record; false at the end of the file. Throws Error naming
  // the file, the record's byte offset and the problem for a bad record.
  bool Next(NavRecord* record);

  std::uint64_t record_count() const { return record_count_; }  // records in the file
  std::uint64_t records_read() const { return next_record_; }
  double FractionRead() const;
  const std::string& path() const { return path_; }

 private:
  void FillBlock();

  std::string path_;
  std::ifstream file_;
  std::uint64_t record_count_ = 0;
  std::uint64_t next_record_ = 0;  // index of the record Next() returns next
  std::vector<double> block_;      // raw doubles of the current block
  std::size_t block_first_ = 0;    // record index of block_[0]
  std::size_t block_records_ = 0;
  double previous_time_ = 0.0;
};

// Reads a whole SBET file. Throws Error (see SbetReader).
std::vector<NavRecord> ReadSbet(const std::string& path);

// Writes records as an SBET file, atomically (temporary file beside it, then rename).
// Records must have strictly increasing, finite times. Throws Error naming the path.
void WriteSbet(const std::string& path, const std::vector<NavRecord>& records);

}  // namespace boresight

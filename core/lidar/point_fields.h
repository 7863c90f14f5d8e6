#pragma once
// The typed fields of a point cloud record (PCD files, ROS sensor_msgs/PointCloud2) and the
// per-point time field the common drivers publish, found by name and type:
//
//   name            type      meaning                                    driver
//   timestamp       float64   absolute, s (ns when above 1e15)           Hesai, PJLab, Livox 2
//   timestamp       uint64    absolute, ns                               Livox (custom)
//   time            float32   relative to the sweep's stamp, s           Velodyne
//   (velodyne_pointcloud) time            float64   absolute, s t               uint32    relative
//   to the sweep's stamp, ns          Ouster offset_time     uint32    relative to the sweep's
//   stamp, ns          Livox time_offset_us  float32   relative to the sweep's stamp, us
//   lidar_align
//
// "auto" takes the first of these names the cloud has (in the order above); the manifest's
// lidar.time_field names one when a cloud has several. A cloud without any is refused: one
// stamp per sweep smears the points of a moving drone by decimetres.

#include <cstdint>
#include <string>
#include <vector>

#include "core/util/gps_time.h"

namespace boresight {

enum class ScalarType : std::uint8_t {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat32,
  kFloat64,
};

int ScalarSize(ScalarType type);        // bytes
std::string ToString(ScalarType type);  // "float32", "uint16", ...
bool IsFloating(ScalarType type);
// The value at `data` (little-endian, unaligned), as a double.
double ReadScalar(const std::uint8_t* data, ScalarType type);
// Whether `value` is exactly representable in an integer `type` (any value fits a float type).
bool FitsScalar(double value, ScalarType type);
// Writes `value` converted to `type` at `data` (little-endian), saturating: out-of-range
// values become the type's limits (float32: infinity), NaN an integer 0.
void WriteScalar(double value, ScalarType type, std::uint8_t* data);

struct PointField {
  std::string name;
  ScalarType type = ScalarType::kFloat32;
  std::uint32_t offset = 0;  // bytes from the start of a record
  std::uint32_t count = 1;   // elements
};

// Index of the field named `name`, or -1.
int FindField(const std::vector<PointField>& fields, const std::string& name);
// "x:float32 y:float32 ..." for messages.
std::string DescribeFields(const std::vector<PointField>& fields);

// How a cloud's per-point times are read.
struct PointTimeField {
  int field = -1;           // index into the fields
  bool relative = false;    // relative to the sweep's stamp (else absolute)
  double scale_to_s = 1.0;  // multiplies the stored value
  std::string description;  // e.g. "'t' (uint32, ns relative to the sweep's stamp)"
};

// Finds the time field: `name` empty or "auto" picks by the table above; otherwise the field
// of that name (a name outside the table: floating types absolute seconds). Returns false and
// says why in *problem (naming the cloud's fields) when there is none or it has the wrong type.
bool FindPointTimeField(const std::vector<PointField>& fields, const std::string& name,
                        PointTimeField* time, std::string* problem);

}  // namespace boresight

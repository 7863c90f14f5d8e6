#include "core/lidar/point_fields.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

namespace boresight {
namespace {

template <typename T>
T Load(const std::uint8_t* data) {
  T value;
  std::memcpy(&value, data, sizeof(T));
  return value;
}

// Converts with saturation: NaN to 0 for integers, out-of-range values to the type's limits
// (or to infinity for float32), never undefined behaviour.
template <typename T>
void Store(double value, std::uint8_t* data) {
  T v;
  if constexpr (std::is_floating_point_v<T>) {
    if (std::isfinite(value) &&
        std::fabs(value) > static_cast<double>(std::numeric_limits<T>::max())) {
      v = value > 0 ? std::numeric_limits<T>::infinity() : -std::numeric_limits<T>::infinity();
    } else {
      v = static_cast<T>(value);
    }
  } else {
    if (std::isnan(value)) {
      v = 0;
    } else if (value <= static_cast<double>(std::numeric_limits<T>::lowest())) {
      v = std::numeric_limits<T>::lowest();
    } else if (value >= static_cast<double>(std::numeric_limits<T>::max())) {
      v = std::numeric_limits<T>::max();
    } else {
      v = static_cast<T>(value);
    }
  }
  std::memcpy(data, &v, sizeof(T));
}

}  // namespace

int ScalarSize(ScalarType type) {
  switch (type) {
    case ScalarType::kInt8:
    case ScalarType::kUint8:
      return 1;
    case ScalarType::kInt16:
    case ScalarType::kUint16:
      return 2;
    case ScalarType::kInt32:
    case ScalarType::kUint32:
    case ScalarType::kFloat32:
      return 4;
    case ScalarType::kInt64:
    case ScalarType::kUint64:
    case ScalarType::kFloat64:
      return 8;
  }
  return 0;
}

std::string ToString(ScalarType type) {
  switch (type) {
    case ScalarType::kInt8:
      return "int8";
    case ScalarType::kUint8:
      return "uint8";
    case ScalarType::kInt16:
      return "int16";
    case ScalarType::kUint16:
      return "uint16";
    case ScalarType::kInt32:
      return "int32";
    case ScalarType::kUint32:
      return "uint32";
    case ScalarType::kInt64:
      return "int64";
    case ScalarType::kUint64:
      return "uint64";
    case ScalarType::kFloat32:
      return "float32";
    case ScalarType::kFloat64:
      return "float64";
  }
  return "?";
}

bool FitsScalar(double value, ScalarType type) {
  if (IsFloating(type)) return true;  // float32 takes any double (to +-inf)
  if (!std::isfinite(value) || value != std::floor(value)) return false;
  switch (type) {
    case ScalarType::kInt8:
      return value >= -128 && value <= 127;
    case ScalarType::kUint8:
      return value >= 0 && value <= 255;
    case ScalarType::kInt16:
      return value >= -32768 && value <= 32767;
    case ScalarType::kUint16:
      return value >= 0 && value <= 65535;
    case ScalarType::kInt32:
      return value >= -2147483648.0 && value <= 2147483647.0;
    case ScalarType::kUint32:
      return value >= 0 && value <= 4294967295.0;
    case ScalarType::kInt64:
      return value >= -9.2e18 && value <= 9.2e18;
    case ScalarType::kUint64:
      return value >= 0 && value <= 1.8e19;
    default:
      return true;
  }
}

bool IsFloating(ScalarType type) {
  return type == ScalarType::kFloat32 || type == ScalarType::kFloat64;
}

double ReadScalar(const std::uint8_t* data, ScalarType type) {
  switch (type) {
    case ScalarType::kInt8:
      return Load<std::int8_t>(data);
    case ScalarType::kUint8:
      return Load<std::uint8_t>(data);
    case ScalarType::kInt16:
      return Load<std::int16_t>(data);
    case ScalarType::kUint16:
      return Load<std::uint16_t>(data);
    case ScalarType::kInt32:
      return Load<std::int32_t>(data);
    case ScalarType::kUint32:
      return Load<std::uint32_t>(data);
    case ScalarType::kInt64:
      return static_cast<double>(Load<std::int64_t>(data));
    case ScalarType::kUint64:
      return static_cast<double>(Load<std::uint64_t>(data));
    case ScalarType::kFloat32:
      return Load<float>(data);
    case ScalarType::kFloat64:
      return Load<double>(data);
  }
  return 0.0;
}

void WriteScalar(double value, ScalarType type, std::uint8_t* data) {
  switch (type) {
    case ScalarType::kInt8:
      return Store<std::int8_t>(value, data);
    case ScalarType::kUint8:
      return Store<std::uint8_t>(value, data);
    case ScalarType::kInt16:
      return Store<std::int16_t>(value, data);
    case ScalarType::kUint16:
      return Store<std::uint16_t>(value, data);
    case ScalarType::kInt32:
      return Store<std::int32_t>(value, data);
    case ScalarType::kUint32:
      return Store<std::uint32_t>(value, data);
    case ScalarType::kInt64:
      return Store<std::int64_t>(value, data);
    case ScalarType::kUint64:
      return Store<std::uint64_t>(value, data);
    case ScalarType::kFloat32:
      return Store<float>(value, data);
    case ScalarType::kFloat64:
      return Store<double>(value, data);
  }
}

int FindField(const std::vector<PointField>& fields, const std::string& name) {
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (fields[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::string DescribeFields(const std::vector<PointField>& fields) {
  std::string text;
  for (const PointField& f : fields) {
    if (!text.empty()) text += ' ';
    text += f.name + ':' + ToString(f.type);
    if (f.count != 1) text += '[' + std::to_string(f.count) + ']';
  }
  return text.empty() ? "(none)" : text;
}

bool FindPointTimeField(const std::vector<PointField>& fields, const std::string& name,
                        PointTimeField* time, std::string* problem) {
  struct Known {
    const char* name;
    ScalarType type;
    bool relative;
    double scale;
    const char* unit;
  };
  static const Known kKnown[] = {
      {"timestamp", ScalarType::kFloat64, false, 1.0, "s, absolute"},
      {"timestamp", ScalarType::kUint64, false, 1e-9, "ns, absolute"},
      {"time", ScalarType::kFloat32, true, 1.0, "s relative to the sweep's stamp"},
      {"time", ScalarType::kFloat64, false, 1.0, "s, absolute"},
      {"t", ScalarType::kUint32, true, 1e-9, "ns relative to the sweep's stamp"},
      {"offset_time", ScalarType::kUint32, true, 1e-9, "ns relative to the sweep's stamp"},
      {"time_offset_us", ScalarType::kFloat32, true, 1e-6, "us relative to the sweep's stamp"},
  };
  const bool automatic = name.empty() || name == "auto";
  for (const Known& k : kKnown) {
    if (!automatic && name != k.name) continue;
    const int index = FindField(fields, k.name);
    if (index < 0 || fields[index].type != k.type) continue;
    time->field = index;
    time->relative = k.relative;
    time->scale_to_s = k.scale;
    time->description = std::string("'") + k.name + "' (" + ToString(k.type) + ", " + k.unit + ")";
    return true;
  }
  if (automatic) {
    *problem =
        "the cloud has no per-point time field (looked for timestamp:float64|uint64, "
        "time:float32|float64, t:uint32, offset_time:uint32, time_offset_us:float32; it has " +
        DescribeFields(fields) +
        "); one stamp per sweep would smear a moving platform's points, so it is refused (name "
        "the field with lidar.time_field if it has another name)";
    return false;
  }
  const int index = FindField(fields, name);
  if (index < 0) {
    *problem = "the cloud has no field '" + name + "' (lidar.time_field; it has " +
               DescribeFields(fields) + ")";
    return false;
  }
  if (!IsFloating(fields[index].type)) {
    *problem = "time field '" + name + "' is " + ToString(fields[index].type) +
               ": only the drivers' own integer time fields (t, offset_time: uint32 ns; "
               "timestamp: uint64 ns) are understood; a field of another name must be a float "
               "of absolute seconds";
    return false;
  }
  time->field = index;
  time->relative = false;
  time->scale_to_s = 1.0;
  time->description = "'" + name + "' (" + ToString(fields[index].type) + ", s, absolute)";
  return true;
}

}  // namespace boresight

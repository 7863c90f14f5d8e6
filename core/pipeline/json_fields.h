#pragma once
// The JSON building blocks of the result form (result_json.h), shared with the desktop app's
// session file, which embeds that form: numbers JSON cannot hold as "inf", "-inf", "nan";
// the six extrinsics; a solver iteration; the options as text; and a reader of one JSON
// object whose every error names the file and the key's path.

#include <Eigen/Core>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/pipeline/pipeline.h"
#include "core/util/error.h"

namespace boresight::json_fields {

using nlohmann::json;

json Num(double v);
json Six(const Extrinsics& e);  // {roll_deg, ..., z_m}
json Iteration(const SolverIteration& it);
json Options(const PipelineOptions& options);  // every PipelineOptionKeys() key: its value as text

// One JSON object with the path that leads to it, for messages. Keys may have a legacy name
// (version 2 session files), tried when the current one is absent.
class Reader {
 public:
  Reader(const json& object, const std::string& source, std::string path)
      : object_(object), source_(source), path_(std::move(path)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& problem) const {
    throw Error(FileErrorMessage(source_, "key '" + Path(key) + "' " + problem));
  }
  bool Has(const char* key, const char* legacy = nullptr) const {
    return object_.contains(key) || (legacy != nullptr && object_.contains(legacy));
  }
  const json& Value(const char* key, const char* legacy = nullptr) const {
    auto it = object_.find(key);
    if (it == object_.end() && legacy != nullptr) it = object_.find(legacy);
    if (it == object_.end()) Fail(key, "is missing");
    return *it;
  }
  double DoubleOf(const json& v, const std::string& key) const {
    if (v.is_number()) return v.get<double>();
    if (v.is_string()) {
      const std::string& s = v.get_ref<const std::string&>();
      if (s == "inf") return std::numeric_limits<double>::infinity();
      if (s == "-inf") return -std::numeric_limits<double>::infinity();
      if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    }
    Fail(key, "is not a number");
  }
  double Double(const char* key, const char* legacy = nullptr) const {
    return DoubleOf(Value(key, legacy), key);
  }
  int Int(const char* key, const char* legacy = nullptr) const {
    const double d = Double(key, legacy);
    if (!(std::abs(d) <= 2e9) || d != std::floor(d)) Fail(key, "is not an integer");
    return static_cast<int>(d);
  }
  // A count: a non-negative integer, also as a decimal string (version 2 byte sizes).
  std::uint64_t Count(const char* key, const char* legacy = nullptr) const {
    const json& v = Value(key, legacy);
    if (v.is_number_unsigned()) return v.get<std::uint64_t>();
    if (v.is_number_integer() && v.get<std::int64_t>() >= 0) return v.get<std::uint64_t>();
    if (v.is_number_float()) {
      const double d = v.get<double>();
      // 2^53: the largest count a double holds exactly (and no cast overflows).
      if (d >= 0 && d <= 9007199254740992.0 && d == std::floor(d))
        return static_cast<std::uint64_t>(d);
    }
    if (v.is_string()) {
      const std::string& s = v.get_ref<const std::string&>();
      std::uint64_t n = 0;
      const auto [end, error] = std::from_chars(s.data(), s.data() + s.size(), n);
      if (error == std::errc() && end == s.data() + s.size() && !s.empty()) return n;
    }
    Fail(key, "is not a count");
  }
  std::size_t Size(const char* key, const char* legacy = nullptr) const {
    return static_cast<std::size_t>(Count(key, legacy));
  }
  bool Bool(const char* key, const char* legacy = nullptr) const {
    const json& v = Value(key, legacy);
    if (!v.is_boolean()) Fail(key, "is not true or false");
    return v.get<bool>();
  }
  std::string String(const char* key, const char* legacy = nullptr) const {
    const json& v = Value(key, legacy);
    if (!v.is_string()) Fail(key, "is not a string");
    return v.get<std::string>();
  }
  Reader Object(const char* key, const char* legacy = nullptr) const {
    const json& v = Value(key, legacy);
    if (!v.is_object()) Fail(key, "is not an object");
    return Reader(v, source_, Path(key));
  }
  const json& Array(const char* key, const char* legacy = nullptr) const {
    const json& v = Value(key, legacy);
    if (!v.is_array()) Fail(key, "is not an array");
    return v;
  }
  Reader Item(const json& array, const char* key, std::size_t i) const {
    const std::string item = std::string(key) + "[" + std::to_string(i) + "]";
    if (!array[i].is_object()) Fail(item, "is not an object");
    return Reader(array[i], source_, Path(item));
  }
  // Calls each(item) for every object of the array `key`.
  template <typename Each>
  void ForEach(const char* key, Each each) const {
    const json& array = Array(key);
    for (std::size_t i = 0; i < array.size(); ++i) each(Item(array, key, i));
  }
  Extrinsics SixOf(const char* key, const char* legacy = nullptr) const {
    const Reader o = Object(key, legacy);
    Extrinsics e;
    for (int i = 0; i < 6; ++i) e[i] = o.Double(Extrinsics::ParameterName(i));
    return e;
  }
  // `numbers` numbers, e.g. a plane or a 3-vector.
  template <int N>
  Eigen::Matrix<double, N, 1> Numbers(const json& v, const std::string& key) const {
    if (!v.is_array() || v.size() != static_cast<std::size_t>(N))
      Fail(key, "needs " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) out(i) = DoubleOf(v[static_cast<std::size_t>(i)], key);
    return out;
  }
  std::vector<double> DoubleList(const char* key) const {
    std::vector<double> out;
    for (const json& v : Array(key)) out.push_back(DoubleOf(v, key));
    return out;
  }
  // Rows of a solver matrix. Files written before the time offset was estimated hold the six
  // extrinsics' leading block.
  template <typename M>
  void Matrix(const char* key, M* m) const {
    const json& rows = Array(key);
    const int n = rows.size() == 6 && m->rows() == kSolverParameterCount ? 6 : m->rows();
    const int cols = m->cols() == kSolverParameterCount ? n : m->cols();
    if (rows.size() != static_cast<std::size_t>(n))
      Fail(key, "needs " + std::to_string(m->rows()) + " rows");
    for (int r = 0; r < n; ++r) {
      const json& row = rows[static_cast<std::size_t>(r)];
      if (!row.is_array() || row.size() != static_cast<std::size_t>(cols))
        Fail(key, "row " + std::to_string(r) + " needs " + std::to_string(cols) + " numbers");
      for (int c = 0; c < cols; ++c) (*m)(r, c) = DoubleOf(row[static_cast<std::size_t>(c)], key);
    }
  }
  ResidualStatistics Stats(const char* key, const char* legacy = nullptr) const {
    const Reader o = Object(key, legacy);
    ResidualStatistics s;
    s.count = o.Size("count");
    s.rms_m = o.Double("rms_m");
    s.q0_m = o.Double("q0_m");
    s.q1_m = o.Double("q1_m");
    s.median_m = o.Double("median_m");
    s.q3_m = o.Double("q3_m");
    s.q4_m = o.Double("q4_m");
    return s;
  }
  PipelineOptions Options(const char* key) const {
    const Reader o = Object(key);
    PipelineOptions options;
    for (auto it = o.object_.begin(); it != o.object_.end(); ++it) {
      if (!it.value().is_string()) o.Fail(it.key(), "is not text");
      try {
        SetPipelineOption(&options, it.key(), it.value().get<std::string>());
      } catch (const Error& e) {
        Fail(key, std::string("holds a bad option: ") + e.what());
      }
    }
    return options;
  }

 private:
  std::string Path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  const json& object_;
  std::string source_;
  std::string path_;
};

inline SolverIteration ReadIteration(const Reader& o) {
  SolverIteration it;
  it.iteration = o.Int("iteration");
  it.cost = o.Double("cost");
  it.cost_change = o.Double("cost_change");
  it.gradient_norm = o.Double("gradient_norm");
  it.step_norm = o.Double("step_norm");
  it.step_successful = o.Bool("step_successful");
  it.estimate = o.SixOf("estimate");
  if (o.Has("time_offset_s")) it.time_offset_s = o.Double("time_offset_s");
  return it;
}

}  // namespace boresight::json_fields

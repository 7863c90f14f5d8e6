#include "ui/model/session_file.h"

#include <QDir>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight::ui {

namespace {

constexpr const char* kFormat = "boresight-session";

// --- writing ----------------------------------------------------------------------------------

QJsonValue Num(double v) {
  if (std::isfinite(v)) return v;
  if (std::isnan(v)) return QStringLiteral("nan");
  return v > 0 ? QStringLiteral("inf") : QStringLiteral("-inf");
}

QJsonValue Count(std::size_t n) { return static_cast<double>(n); }

QJsonObject SixValues(const Extrinsics& e) {
  QJsonObject o;
  for (int i = 0; i < 6; ++i) o[Extrinsics::ParameterName(i)] = Num(e[i]);
  return o;
}

template <typename Matrix>
QJsonArray Rows(const Matrix& m) {
  QJsonArray rows;
  for (int r = 0; r < m.rows(); ++r) {
    QJsonArray row;
    for (int c = 0; c < m.cols(); ++c) row.append(Num(m(r, c)));
    rows.append(row);
  }
  return rows;
}

QJsonObject OptionsJson(const PipelineOptions& options) {
  QJsonObject o;
  for (const std::string& key : PipelineOptionKeys()) {
    o[QString::fromStdString(key)] = QString::fromStdString(GetPipelineOption(options, key));
  }
  return o;
}

QJsonObject StatsJson(const ResidualStatistics& s) {
  return QJsonObject{{"count", Count(s.count)},     {"rms_m", Num(s.rms_m)},
                     {"q0_m", Num(s.q0_m)},         {"q1_m", Num(s.q1_m)},
                     {"median_m", Num(s.median_m)}, {"q3_m", Num(s.q3_m)},
                     {"q4_m", Num(s.q4_m)}};
}

QJsonObject IterationJson(const SolverIteration& it) {
  return QJsonObject{
      {"iteration", it.iteration},          {"cost", Num(it.cost)},
      {"cost_change", Num(it.cost_change)}, {"gradient_norm", Num(it.gradient_norm)},
      {"step_norm", Num(it.step_norm)},     {"step_successful", it.step_successful},
      {"estimate", SixValues(it.estimate)}, {"time_offset_s", Num(it.time_offset_s)}};
}

QJsonObject SolveJson(const SolverResult& s) {
  QJsonObject o;
  o["converged"] = s.converged;
  o["cancelled"] = s.cancelled;
  o["usable"] = s.usable;
  o["message"] = QString::fromStdString(s.message);
  o["initial"] = SixValues(s.initial);
  o["estimate"] = SixValues(s.estimate);
  o["initial_time_offset_s"] = Num(s.initial_time_offset_s);
  o["time_offset_s"] = Num(s.time_offset_s);
  o["time_offset_estimated"] = s.time_offset_estimated;
  QJsonArray planes;
  for (const Eigen::Vector4d& p : s.planes) {
    planes.append(QJsonArray{Num(p[0]), Num(p[1]), Num(p[2]), Num(p[3])});
  }
  o["planes"] = planes;
  QJsonArray iterations;
  for (const SolverIteration& it : s.iterations) iterations.append(IterationJson(it));
  o["iterations"] = iterations;
  o["initial_cost"] = Num(s.initial_cost);
  o["final_cost"] = Num(s.final_cost);
  o["sigma0_m"] = Num(s.sigma0_m);
  o["point_count"] = Count(s.point_count);
  o["group_count"] = Count(s.group_count);
  o["outliers_rejected"] = Count(s.outliers_rejected);
  o["outlier_limit_m"] = Num(s.outlier_limit_m);
  o["residuals_before"] = StatsJson(s.residuals_before);
  o["residuals_after"] = StatsJson(s.residuals_after);
  o["covariance"] = Rows(s.covariance);
  o["correlation"] = Rows(s.correlation);
  QJsonObject observability;
  QJsonArray parameters;
  for (const ParameterVerdict& v : s.observability.parameters) {
    parameters.append(QJsonObject{{"determined", v.determined},
                                  {"sigma", Num(v.sigma)},
                                  {"variance_inflation", Num(v.variance_inflation)},
                                  {"most_correlated_with", v.most_correlated_with},
                                  {"correlation", Num(v.correlation)},
                                  {"advice", QString::fromStdString(v.advice)}});
  }
  observability["parameters"] = parameters;
  observability["normal_eigenvalues"] = Rows(s.observability.normal_eigenvalues);
  observability["normal_eigenvectors"] = Rows(s.observability.normal_eigenvectors);
  observability["condition_number"] = Num(s.observability.condition_number);
  o["observability"] = observability;
  return o;
}

QJsonObject ResultJson(const CalibrationResult& r) {
  QJsonObject o;
  o["usable"] = r.usable;
  o["message"] = QString::fromStdString(r.message);
  o["flight_name"] = QString::fromStdString(r.flight_name);
  o["software_version"] = QString::fromStdString(r.software_version);
  o["initial"] = SixValues(r.initial);
  o["estimate"] = SixValues(r.estimate);
  o["initial_lidar_time_offset_s"] = Num(r.initial_lidar_time_offset_s);
  o["lidar_time_offset_s"] = Num(r.lidar_time_offset_s);
  o["solve"] = SolveJson(r.solve);
  if (r.information_floor.computed) {
    const InformationFloorEstimate& f = r.information_floor;
    QJsonArray sigma;
    for (int i = 0; i < kSolverParameterCount; ++i) sigma.append(Num(f.sigma(i)));
    o["information_floor"] = QJsonObject{{"sigma", sigma},
                                         {"points", Count(f.points)},
                                         {"records", Count(f.records)},
                                         {"range_sigma_m", Num(f.noise.range_sigma_m)}};
  }
  QJsonArray history;
  for (const OuterIteration& h : r.history) {
    history.append(QJsonObject{{"index", h.index},
                               {"estimate", SixValues(h.estimate)},
                               {"cost", Num(h.cost)},
                               {"solver_iterations", h.solver_iterations},
                               {"planes_detected", Count(h.planes_detected)},
                               {"groups", Count(h.groups)},
                               {"points_used", Count(h.points_used)},
                               {"residuals", StatsJson(h.residuals)},
                               {"max_angle_change_deg", Num(h.max_angle_change_deg)},
                               {"max_lever_change_m", Num(h.max_lever_change_m)},
                               {"lidar_time_offset_s", Num(h.lidar_time_offset_s)},
                               {"time_offset_change_s", Num(h.time_offset_change_s)},
                               {"turn_points_used", Count(h.turn_points_used)}});
  }
  o["history"] = history;
  QJsonArray lines;
  for (const FlightLine& l : r.lines) {
    lines.append(QJsonObject{{"id", l.id},
                             {"begin_time_gps_sow", Num(l.begin_time_gps_sow)},
                             {"end_time_gps_sow", Num(l.end_time_gps_sow)},
                             {"heading_deg", Num(l.heading_deg)},
                             {"height_m", Num(l.height_m)},
                             {"mean_speed_mps", Num(l.mean_speed_mps)},
                             {"length_m", Num(l.length_m)},
                             {"record_count", Count(l.record_count)},
                             {"point_count", Count(l.point_count)}});
  }
  o["lines"] = lines;
  QJsonArray pairs;
  for (const LinePairSeparation& p : r.line_pairs) {
    pairs.append(QJsonObject{{"line_a", p.line_a},
                             {"line_b", p.line_b},
                             {"shared_groups", p.shared_groups},
                             {"mean_before_m", Num(p.mean_before_m)},
                             {"mean_after_m", Num(p.mean_after_m)}});
  }
  o["line_pairs"] = pairs;
  QJsonArray inputs;
  for (const InputFile& f : r.inputs) {
    inputs.append(QJsonObject{{"role", QString::fromStdString(f.role)},
                              {"path", QString::fromStdString(f.path)},
                              {"size_bytes", QString::number(f.size_bytes)},
                              {"sha256", QString::fromStdString(f.sha256)}});
  }
  o["inputs"] = inputs;
  QJsonArray timings;
  for (const StageTiming& t : r.timings) {
    timings.append(
        QJsonObject{{"stage", QString::fromStdString(t.stage)}, {"seconds", Num(t.seconds)}});
  }
  o["timings"] = timings;
  o["options"] = OptionsJson(r.options);
  return o;
}

QJsonObject Ref(const PlaneRef& r) {
  return QJsonObject{{"line", r.line_id}, {"plane", r.plane_index}};
}

QJsonArray Refs(const std::vector<PlaneRef>& refs) {
  QJsonArray a;
  for (const PlaneRef& r : refs) a.append(Ref(r));
  return a;
}

// --- reading ----------------------------------------------------------------------------------

// Reads members of one JSON object; every error names the file and the key's path.
class Reader {
 public:
  Reader(const QJsonObject& object, std::string source, std::string path)
      : object_(object), source_(std::move(source)), path_(std::move(path)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& problem) const {
    throw Error(FileErrorMessage(source_, Path(key) + " " + problem));
  }
  bool Has(const char* key) const { return object_.contains(QLatin1String(key)); }
  QJsonValue Value(const char* key) const {
    const QJsonValue v = object_.value(QLatin1String(key));
    if (v.isUndefined()) Fail(key, "is missing");
    return v;
  }
  double Double(const char* key) const { return DoubleOf(Value(key), key); }
  double DoubleOf(const QJsonValue& v, const std::string& key) const {
    if (v.isDouble()) return v.toDouble();
    const QString s = v.toString();
    if (s == QLatin1String("inf")) return std::numeric_limits<double>::infinity();
    if (s == QLatin1String("-inf")) return -std::numeric_limits<double>::infinity();
    if (s == QLatin1String("nan")) return std::numeric_limits<double>::quiet_NaN();
    Fail(key, "is not a number");
  }
  int Int(const char* key) const {
    const double d = Double(key);
    if (d != std::floor(d) || std::abs(d) > 2e9) Fail(key, "is not an integer");
    return static_cast<int>(d);
  }
  std::size_t Size(const char* key) const {
    const double d = Double(key);
    // 2^53: the largest count a JSON double holds exactly (and no cast overflows).
    if (!(d >= 0 && d <= 9007199254740992.0) || d != std::floor(d)) Fail(key, "is not a count");
    return static_cast<std::size_t>(d);
  }
  bool Bool(const char* key) const {
    const QJsonValue v = Value(key);
    if (!v.isBool()) Fail(key, "is not true or false");
    return v.toBool();
  }
  std::string String(const char* key) const {
    const QJsonValue v = Value(key);
    if (!v.isString()) Fail(key, "is not a string");
    return v.toString().toStdString();
  }
  Reader Object(const char* key) const {
    const QJsonValue v = Value(key);
    if (!v.isObject()) Fail(key, "is not an object");
    return Reader(v.toObject(), source_, Path(key));
  }
  QJsonArray Array(const char* key) const {
    const QJsonValue v = Value(key);
    if (!v.isArray()) Fail(key, "is not an array");
    return v.toArray();
  }
  Reader Item(const QJsonArray& array, const char* key, int i) const {
    if (!array[i].isObject()) Fail(key, "item " + std::to_string(i) + " is not an object");
    return Reader(array[i].toObject(), source_, Path(key) + "[" + std::to_string(i) + "]");
  }
  Extrinsics Six(const char* key) const {
    const Reader o = Object(key);
    Extrinsics e;
    for (int i = 0; i < 6; ++i) e[i] = o.Double(Extrinsics::ParameterName(i));
    return e;
  }
  template <typename M>
  void ReadMatrix(const char* key, M* m) const {
    const QJsonArray rows = Array(key);
    // Files written before the time offset was estimated hold the six extrinsics' leading
    // block of the solver's matrices.
    const int n = rows.size() == 6 && m->rows() == kSolverParameterCount ? 6 : m->rows();
    const int cols = m->cols() == kSolverParameterCount ? n : m->cols();
    if (rows.size() != n) Fail(key, "needs " + std::to_string(m->rows()) + " rows");
    for (int r = 0; r < n; ++r) {
      const QJsonArray row = rows[r].toArray();
      if (row.size() != cols) {
        Fail(key, "row " + std::to_string(r) + " needs " + std::to_string(cols) + " numbers");
      }
      for (int c = 0; c < cols; ++c) (*m)(r, c) = DoubleOf(row[c], key);
    }
  }
  ResidualStatistics Stats(const char* key) const {
    const Reader o = Object(key);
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
      try {
        SetPipelineOption(&options, it.key().toStdString(), it.value().toString().toStdString());
      } catch (const Error& e) {
        Fail(key, std::string(": ") + e.what());
      }
    }
    return options;
  }

 private:
  std::string Path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  QJsonObject object_;
  std::string source_;
  std::string path_;
};

SolverIteration ReadIteration(const Reader& o) {
  SolverIteration it;
  it.iteration = o.Int("iteration");
  it.cost = o.Double("cost");
  it.cost_change = o.Double("cost_change");
  it.gradient_norm = o.Double("gradient_norm");
  it.step_norm = o.Double("step_norm");
  it.step_successful = o.Bool("step_successful");
  it.estimate = o.Six("estimate");
  if (o.Has("time_offset_s")) it.time_offset_s = o.Double("time_offset_s");
  return it;
}

SolverResult ReadSolve(const Reader& o) {
  SolverResult s;
  s.converged = o.Bool("converged");
  s.cancelled = o.Bool("cancelled");
  s.usable = o.Bool("usable");
  s.message = o.String("message");
  s.initial = o.Six("initial");
  s.estimate = o.Six("estimate");
  // Added with the time offset: optional.
  if (o.Has("time_offset_s")) {
    s.initial_time_offset_s = o.Double("initial_time_offset_s");
    s.time_offset_s = o.Double("time_offset_s");
    s.time_offset_estimated = o.Bool("time_offset_estimated");
  }
  const QJsonArray planes = o.Array("planes");
  for (int i = 0; i < planes.size(); ++i) {
    const QJsonArray p = planes[i].toArray();
    if (p.size() != 4) o.Fail("planes", "item " + std::to_string(i) + " needs 4 numbers");
    s.planes.emplace_back(o.DoubleOf(p[0], "planes"), o.DoubleOf(p[1], "planes"),
                          o.DoubleOf(p[2], "planes"), o.DoubleOf(p[3], "planes"));
  }
  const QJsonArray iterations = o.Array("iterations");
  for (int i = 0; i < iterations.size(); ++i) {
    s.iterations.push_back(ReadIteration(o.Item(iterations, "iterations", i)));
  }
  s.initial_cost = o.Double("initial_cost");
  s.final_cost = o.Double("final_cost");
  s.sigma0_m = o.Double("sigma0_m");
  s.point_count = o.Size("point_count");
  s.group_count = o.Size("group_count");
  // Added after the first version 2 files: optional.
  if (o.Has("outliers_rejected")) s.outliers_rejected = o.Size("outliers_rejected");
  if (o.Has("outlier_limit_m")) s.outlier_limit_m = o.Double("outlier_limit_m");
  s.residuals_before = o.Stats("residuals_before");
  s.residuals_after = o.Stats("residuals_after");
  o.ReadMatrix("covariance", &s.covariance);
  o.ReadMatrix("correlation", &s.correlation);
  const Reader obs = o.Object("observability");
  const QJsonArray parameters = obs.Array("parameters");
  if (parameters.size() != 6 && parameters.size() != kSolverParameterCount) {
    obs.Fail("parameters", "needs " + std::to_string(kSolverParameterCount) + " items");
  }
  for (int i = 0; i < parameters.size(); ++i) {
    const Reader p = obs.Item(parameters, "parameters", i);
    ParameterVerdict& v = s.observability.parameters[i];
    v.determined = p.Bool("determined");
    v.sigma = p.Double("sigma");
    v.variance_inflation = p.Double("variance_inflation");
    v.most_correlated_with = p.Int("most_correlated_with");
    v.correlation = p.Double("correlation");
    v.advice = p.String("advice");
  }
  obs.ReadMatrix("normal_eigenvalues", &s.observability.normal_eigenvalues);
  obs.ReadMatrix("normal_eigenvectors", &s.observability.normal_eigenvectors);
  s.observability.condition_number = obs.Double("condition_number");
  return s;
}

std::shared_ptr<CalibrationResult> ReadResult(const Reader& o) {
  auto r = std::make_shared<CalibrationResult>();
  r->usable = o.Bool("usable");
  r->message = o.String("message");
  r->flight_name = o.String("flight_name");
  r->software_version = o.String("software_version");
  r->initial = o.Six("initial");
  r->estimate = o.Six("estimate");
  if (o.Has("lidar_time_offset_s")) {
    r->initial_lidar_time_offset_s = o.Double("initial_lidar_time_offset_s");
    r->lidar_time_offset_s = o.Double("lidar_time_offset_s");
  }
  r->solve = ReadSolve(o.Object("solve"));
  if (o.Has("information_floor")) {
    const Reader f = o.Object("information_floor");
    const QJsonArray sigma = f.Array("sigma");
    if (sigma.size() != kSolverParameterCount) {
      f.Fail("sigma", "does not hold " + std::to_string(kSolverParameterCount) + " values");
    }
    r->information_floor.computed = true;
    for (int i = 0; i < kSolverParameterCount; ++i)
      r->information_floor.sigma(i) = f.DoubleOf(sigma[i], "sigma");
    r->information_floor.points = f.Size("points");
    r->information_floor.records = f.Size("records");
    r->information_floor.noise.range_sigma_m = f.Double("range_sigma_m");
  }
  const QJsonArray history = o.Array("history");
  for (int i = 0; i < history.size(); ++i) {
    const Reader h = o.Item(history, "history", i);
    OuterIteration outer;
    outer.index = h.Int("index");
    outer.estimate = h.Six("estimate");
    outer.cost = h.Double("cost");
    outer.solver_iterations = h.Int("solver_iterations");
    outer.planes_detected = h.Size("planes_detected");
    outer.groups = h.Size("groups");
    outer.points_used = h.Size("points_used");
    outer.residuals = h.Stats("residuals");
    outer.max_angle_change_deg = h.Double("max_angle_change_deg");
    outer.max_lever_change_m = h.Double("max_lever_change_m");
    if (h.Has("lidar_time_offset_s")) {
      outer.lidar_time_offset_s = h.Double("lidar_time_offset_s");
      outer.time_offset_change_s = h.Double("time_offset_change_s");
      outer.turn_points_used = h.Size("turn_points_used");
    }
    r->history.push_back(outer);
  }
  const QJsonArray lines = o.Array("lines");
  for (int i = 0; i < lines.size(); ++i) {
    const Reader l = o.Item(lines, "lines", i);
    FlightLine line;
    line.id = l.Int("id");
    line.begin_time_gps_sow = l.Double("begin_time_gps_sow");
    line.end_time_gps_sow = l.Double("end_time_gps_sow");
    line.heading_deg = l.Double("heading_deg");
    line.height_m = l.Double("height_m");
    line.mean_speed_mps = l.Double("mean_speed_mps");
    line.length_m = l.Double("length_m");
    line.record_count = l.Size("record_count");
    line.point_count = l.Size("point_count");
    r->lines.push_back(line);
  }
  const QJsonArray pairs = o.Array("line_pairs");
  for (int i = 0; i < pairs.size(); ++i) {
    const Reader p = o.Item(pairs, "line_pairs", i);
    LinePairSeparation s;
    s.line_a = p.Int("line_a");
    s.line_b = p.Int("line_b");
    s.shared_groups = p.Int("shared_groups");
    s.mean_before_m = p.Double("mean_before_m");
    s.mean_after_m = p.Double("mean_after_m");
    r->line_pairs.push_back(s);
  }
  const QJsonArray inputs = o.Array("inputs");
  for (int i = 0; i < inputs.size(); ++i) {
    const Reader f = o.Item(inputs, "inputs", i);
    InputFile file;
    file.role = f.String("role");
    file.path = f.String("path");
    bool ok = false;
    file.size_bytes = QString::fromStdString(f.String("size_bytes")).toULongLong(&ok);
    if (!ok) f.Fail("size_bytes", "is not a byte count");
    file.sha256 = f.String("sha256");
    r->inputs.push_back(file);
  }
  const QJsonArray timings = o.Array("timings");
  for (int i = 0; i < timings.size(); ++i) {
    const Reader t = o.Item(timings, "timings", i);
    r->timings.push_back({t.String("stage"), t.Double("seconds")});
  }
  r->options = o.Options("options");
  return r;
}

// Version 1 kept a summary of the result: enough for the results panel, not for exports.
std::shared_ptr<CalibrationResult> ReadSummaryResult(const QJsonObject& r,
                                                     const std::string& source) {
  const Reader reader(r, source, "last_result");
  auto result = std::make_shared<CalibrationResult>();
  result->usable = r.value("usable").toBool();
  result->message = r.value("message").toString().toStdString();
  result->initial = reader.Six("initial");
  result->estimate = reader.Six("estimate");
  result->solve.initial = result->initial;
  result->solve.estimate = result->estimate;
  result->solve.usable = result->usable;
  const QJsonObject sigma = r.value("sigma").toObject();
  const QJsonObject determined = r.value("determined").toObject();
  const QJsonObject advice = r.value("advice").toObject();
  for (int i = 0; i < 6; ++i) {
    const char* name = Extrinsics::ParameterName(i);
    const double s = sigma.value(name).toDouble(-1.0);
    result->solve.covariance(i, i) = s >= 0 ? s * s : std::numeric_limits<double>::infinity();
    ParameterVerdict& v = result->solve.observability.parameters[i];
    v.determined = determined.value(name).toBool(true);
    v.sigma = s >= 0 ? s : std::numeric_limits<double>::infinity();
    v.advice = advice.value(name).toString().toStdString();
  }
  result->solve.residuals_before.rms_m = r.value("rms_before_m").toDouble();
  result->solve.residuals_after.rms_m = r.value("rms_after_m").toDouble();
  result->solve.sigma0_m = r.value("sigma0_m").toDouble();
  result->solve.point_count = r.contains("points") ? reader.Size("points") : 0;
  result->solve.group_count = r.contains("groups") ? reader.Size("groups") : 0;
  return result;
}

PlaneRef ReadRef(const QJsonValue& v, const std::string& source) {
  const QJsonObject o = v.toObject();
  if (!o.value("line").isDouble() || !o.value("plane").isDouble()) {
    throw Error(FileErrorMessage(source, "a plane reference needs integer \"line\" and \"plane\""));
  }
  return PlaneRef{o.value("line").toInt(), o.value("plane").toInt()};
}

std::vector<PlaneRef> ReadRefs(const QJsonValue& v, const std::string& source) {
  std::vector<PlaneRef> out;
  for (const QJsonValue& item : v.toArray()) out.push_back(ReadRef(item, source));
  return out;
}

}  // namespace

std::vector<std::string> ChangedInputs(const std::vector<InputFile>& recorded,
                                       const std::vector<InputFile>& current) {
  std::vector<std::string> changed;
  for (const InputFile& r : recorded) {
    const auto it = std::find_if(current.begin(), current.end(),
                                 [&](const InputFile& c) { return c.role == r.role; });
    if (it == current.end() || it->size_bytes != r.size_bytes || it->sha256 != r.sha256) {
      changed.push_back(r.role);
    }
  }
  return changed;
}

std::string SessionToJson(const SessionFile& session) {
  QJsonObject root;
  root["format"] = kFormat;
  root["version"] = kSessionVersion;
  root["manifest"] = session.manifest_path;
  root["options"] = OptionsJson(session.options);
  root["initial_extrinsics"] = SixValues(session.initial);
  QJsonObject manual;
  QJsonArray groups, splits;
  for (const auto& g : session.manual.groups) groups.append(Refs(g));
  for (const auto& s : session.manual.splits) splits.append(Refs(s));
  manual["groups"] = groups;
  manual["excluded"] = Refs(session.manual.excluded);
  manual["splits"] = splits;
  root["manual_associations"] = manual;
  // A summary read from a version 1 file cannot be written as a full result: leave it out.
  if (session.result && !session.result_is_summary) {
    root["last_result"] = ResultJson(*session.result);
    if (session.trace) {
      QJsonArray trace;
      for (const SolverTraceEntry& e : *session.trace) {
        trace.append(
            QJsonObject{{"round", e.outer_iteration}, {"iteration", IterationJson(e.iteration)}});
      }
      root["solver_trace"] = trace;
    }
  }
  return QJsonDocument(root).toJson(QJsonDocument::Indented).toStdString();
}

SessionFile SessionFromJson(const std::string& text, const std::string& source) {
  QJsonParseError parse_error;
  const QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(text), &parse_error);
  if (doc.isNull()) {
    throw Error(FileErrorMessage(source, static_cast<std::uint64_t>(parse_error.offset),
                                 "not valid JSON: " + parse_error.errorString().toStdString()));
  }
  const QJsonObject root = doc.object();
  if (root.value("format").toString() != kFormat) {
    throw Error(FileErrorMessage(
        source, "not a boresight session (\"format\" is not \"" + std::string(kFormat) + "\")"));
  }
  const int version = root.value("version").toInt();
  if (version < 1 || version > kSessionVersion) {
    throw Error(FileErrorMessage(source, "unsupported session version " + std::to_string(version) +
                                             " (this boresight-studio reads 1 to " +
                                             std::to_string(kSessionVersion) + ")"));
  }
  const Reader reader(root, source, "");
  SessionFile session;
  session.manifest_path = root.value("manifest").toString();
  if (session.manifest_path.isEmpty()) {
    throw Error(FileErrorMessage(source, "\"manifest\" is missing"));
  }
  session.options = reader.Options("options");
  session.initial = reader.Six("initial_extrinsics");
  const QJsonObject manual = root.value("manual_associations").toObject();
  for (const QJsonValue& g : manual.value("groups").toArray()) {
    session.manual.groups.push_back(ReadRefs(g, source));
  }
  session.manual.excluded = ReadRefs(manual.value("excluded"), source);
  for (const QJsonValue& s : manual.value("splits").toArray()) {
    session.manual.splits.push_back(ReadRefs(s, source));
  }
  if (root.contains("last_result")) {
    if (version == 1) {
      session.result = ReadSummaryResult(root.value("last_result").toObject(), source);
      session.result_is_summary = true;
    } else {
      session.result = ReadResult(reader.Object("last_result"));
      if (root.contains("solver_trace")) {
        auto trace = std::make_shared<SolverTrace>();
        const QJsonArray items = reader.Array("solver_trace");
        for (int i = 0; i < items.size(); ++i) {
          const Reader item = reader.Item(items, "solver_trace", i);
          trace->push_back({item.Int("round"), ReadIteration(item.Object("iteration"))});
        }
        session.trace = trace;
      }
    }
  }
  return session;
}

void WriteSessionFile(const QString& path, const SessionFile& session) {
  WriteFileAtomically(path.toStdString(), SessionToJson(session));
}

SessionFile ReadSessionFile(const QString& path) {
  SessionFile session = SessionFromJson(ReadWholeFile(path.toStdString()), path.toStdString());
  // A relative manifest path is relative to the session file.
  if (QFileInfo(session.manifest_path).isRelative()) {
    session.manifest_path =
        QFileInfo(QFileInfo(path).absoluteDir(), session.manifest_path).absoluteFilePath();
  }
  return session;
}

}  // namespace boresight::ui

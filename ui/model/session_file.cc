#include "ui/model/session_file.h"

#include <QDir>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/pipeline/result_json.h"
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

QJsonObject SixValues(const Extrinsics& e) {
  QJsonObject o;
  for (int i = 0; i < 6; ++i) o[Extrinsics::ParameterName(i)] = Num(e[i]);
  return o;
}

QJsonObject OptionsJson(const PipelineOptions& options) {
  QJsonObject o;
  for (const std::string& key : PipelineOptionKeys()) {
    o[QString::fromStdString(key)] = QString::fromStdString(GetPipelineOption(options, key));
  }
  return o;
}

QJsonObject IterationJson(const SolverIteration& it) {
  return QJsonObject{
      {"iteration", it.iteration},          {"cost", Num(it.cost)},
      {"cost_change", Num(it.cost_change)}, {"gradient_norm", Num(it.gradient_norm)},
      {"step_norm", Num(it.step_norm)},     {"step_successful", it.step_successful},
      {"estimate", SixValues(it.estimate)}, {"time_offset_s", Num(it.time_offset_s)}};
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
    // The core's lossless form, as an object of this document.
    root["last_result"] =
        QJsonDocument::fromJson(QByteArray::fromStdString(CalibrationResultToJson(*session.result)))
            .object();
    if (session.trace) {
      QJsonArray trace;
      for (const SolverTraceEntry& e : *session.trace) {
        trace.append(
            QJsonObject{{"round", e.outer_iteration}, {"iteration", IterationJson(e.iteration)}});
      }
      root["solver_trace"] = trace;
    }
  }
  if (session.profile) {
    root["profile"] = QJsonObject{{"a_east_m", Num(session.profile->a_m.x())},
                                  {"a_north_m", Num(session.profile->a_m.y())},
                                  {"b_east_m", Num(session.profile->b_m.x())},
                                  {"b_north_m", Num(session.profile->b_m.y())},
                                  {"width_m", Num(session.profile->width_m)}};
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
      const QJsonValue last = root.value("last_result");
      if (!last.isObject()) reader.Fail("last_result", "is not an object");
      session.result = std::make_shared<CalibrationResult>(CalibrationResultFromJson(
          QJsonDocument(last.toObject()).toJson(QJsonDocument::Compact).toStdString(), source,
          "last_result"));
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
  if (root.contains("profile")) {
    const Reader profile = reader.Object("profile");
    ProfileSection section;
    section.a_m = Eigen::Vector2d(profile.Double("a_east_m"), profile.Double("a_north_m"));
    section.b_m = Eigen::Vector2d(profile.Double("b_east_m"), profile.Double("b_north_m"));
    section.width_m = profile.Double("width_m");
    if (!section.Valid()) {
      reader.Fail("profile", "is not a section (two distinct points and a width of 0 to 1000 m)");
    }
    session.profile = section;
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

#include "ui/model/session_file.h"

#include <QDir>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <cmath>
#include <limits>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight::ui {

namespace {

constexpr const char* kFormat = "boresight-session";
constexpr int kVersion = 1;

QJsonObject SixValues(const Extrinsics& e) {
  QJsonObject o;
  for (int i = 0; i < 6; ++i) o[Extrinsics::ParameterName(i)] = e[i];
  return o;
}

Extrinsics ReadSix(const QJsonObject& o, const std::string& source, const char* what) {
  Extrinsics e;
  for (int i = 0; i < 6; ++i) {
    const QJsonValue v = o.value(Extrinsics::ParameterName(i));
    if (!v.isDouble()) {
      throw Error(FileErrorMessage(source, std::string(what) + "." + Extrinsics::ParameterName(i) +
                                               " is missing or not a number"));
    }
    e[i] = v.toDouble();
  }
  return e;
}

QJsonObject Ref(const PlaneRef& r) {
  return QJsonObject{{"line", r.line_id}, {"plane", r.plane_index}};
}

QJsonArray Refs(const std::vector<PlaneRef>& refs) {
  QJsonArray a;
  for (const PlaneRef& r : refs) a.append(Ref(r));
  return a;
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

std::string SessionToJson(const SessionFile& session) {
  QJsonObject root;
  root["format"] = kFormat;
  root["version"] = kVersion;
  root["manifest"] = session.manifest_path;
  QJsonObject options;
  for (const std::string& key : PipelineOptionKeys()) {
    options[QString::fromStdString(key)] =
        QString::fromStdString(GetPipelineOption(session.options, key));
  }
  root["options"] = options;
  root["initial_extrinsics"] = SixValues(session.initial);
  QJsonObject manual;
  QJsonArray groups, splits;
  for (const auto& g : session.manual.groups) groups.append(Refs(g));
  for (const auto& s : session.manual.splits) splits.append(Refs(s));
  manual["groups"] = groups;
  manual["excluded"] = Refs(session.manual.excluded);
  manual["splits"] = splits;
  root["manual_associations"] = manual;
  if (session.result) {
    const CalibrationResult& r = *session.result;
    QJsonObject result;
    result["usable"] = r.usable;
    result["message"] = QString::fromStdString(r.message);
    result["initial"] = SixValues(r.initial);
    result["estimate"] = SixValues(r.estimate);
    const std::array<double, 6> sigma = r.solve.Sigma();
    QJsonObject sigma_json, determined, advice;
    for (int i = 0; i < 6; ++i) {
      const char* name = Extrinsics::ParameterName(i);
      // JSON has no infinity: an undetermined sigma is written as -1.
      sigma_json[name] = std::isfinite(sigma[i]) ? sigma[i] : -1.0;
      determined[name] = r.solve.observability.parameters[i].determined;
      advice[name] = QString::fromStdString(r.solve.observability.parameters[i].advice);
    }
    result["sigma"] = sigma_json;
    result["determined"] = determined;
    result["advice"] = advice;
    result["rms_before_m"] = r.solve.residuals_before.rms_m;
    result["rms_after_m"] = r.solve.residuals_after.rms_m;
    result["sigma0_m"] = r.solve.sigma0_m;
    result["points"] = static_cast<double>(r.solve.point_count);
    result["groups"] = static_cast<double>(r.solve.group_count);
    root["last_result"] = result;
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
  if (root.value("version").toInt() != kVersion) {
    throw Error(FileErrorMessage(
        source, "unsupported session version " + std::to_string(root.value("version").toInt())));
  }
  SessionFile session;
  session.manifest_path = root.value("manifest").toString();
  if (session.manifest_path.isEmpty()) {
    throw Error(FileErrorMessage(source, "\"manifest\" is missing"));
  }
  const QJsonObject options = root.value("options").toObject();
  for (auto it = options.begin(); it != options.end(); ++it) {
    try {
      SetPipelineOption(&session.options, it.key().toStdString(),
                        it.value().toString().toStdString());
    } catch (const Error& e) {
      throw Error(FileErrorMessage(source, std::string("options: ") + e.what()));
    }
  }
  session.initial =
      ReadSix(root.value("initial_extrinsics").toObject(), source, "initial_extrinsics");
  const QJsonObject manual = root.value("manual_associations").toObject();
  for (const QJsonValue& g : manual.value("groups").toArray()) {
    session.manual.groups.push_back(ReadRefs(g, source));
  }
  session.manual.excluded = ReadRefs(manual.value("excluded"), source);
  for (const QJsonValue& s : manual.value("splits").toArray()) {
    session.manual.splits.push_back(ReadRefs(s, source));
  }
  if (root.contains("last_result")) {
    const QJsonObject r = root.value("last_result").toObject();
    auto result = std::make_shared<CalibrationResult>();
    result->usable = r.value("usable").toBool();
    result->message = r.value("message").toString().toStdString();
    result->initial = ReadSix(r.value("initial").toObject(), source, "last_result.initial");
    result->estimate = ReadSix(r.value("estimate").toObject(), source, "last_result.estimate");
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
    result->solve.point_count = static_cast<std::size_t>(r.value("points").toDouble());
    result->solve.group_count = static_cast<std::size_t>(r.value("groups").toDouble());
    session.result = result;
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

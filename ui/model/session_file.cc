#include "ui/model/session_file.h"

#include <QDir>
#include <QFileInfo>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/pipeline/json_fields.h"
#include "core/pipeline/result_json.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight::ui {

namespace {

using json_fields::Num;
using json_fields::Reader;
using json_fields::Six;
using nlohmann::json;

constexpr const char* kFormat = "boresight-session";

json Refs(const std::vector<PlaneRef>& refs) {
  json a = json::array();
  for (const PlaneRef& r : refs) a.push_back({{"line", r.line_id}, {"plane", r.plane_index}});
  return a;
}

std::vector<PlaneRef> ReadRefs(const Reader& owner, const json& array, const std::string& key) {
  std::vector<PlaneRef> out;
  if (!array.is_array()) owner.Fail(key, "is not an array of plane references");
  for (std::size_t i = 0; i < array.size(); ++i) {
    const Reader ref = owner.Item(array, key.c_str(), i);
    out.push_back(PlaneRef{ref.Int("line"), ref.Int("plane")});
  }
  return out;
}

// A member of `o` when it has `key` with the type `pred` accepts, else `fallback` (version 1
// summaries were written leniently).
template <typename T, typename Pred>
T ValueOr(const json& o, const char* key, Pred pred, T fallback) {
  const auto it = o.find(key);
  return it != o.end() && pred(*it) ? it->get<T>() : fallback;
}

// Version 1 kept a summary of the result: enough for the results panel, not for exports.
std::shared_ptr<CalibrationResult> ReadSummaryResult(const json& r, const std::string& source) {
  const Reader reader(r, source, "last_result");
  auto result = std::make_shared<CalibrationResult>();
  const auto is_bool = [](const json& v) { return v.is_boolean(); };
  const auto is_number = [](const json& v) { return v.is_number(); };
  const auto is_string = [](const json& v) { return v.is_string(); };
  const auto is_object = [](const json& v) { return v.is_object(); };
  result->usable = ValueOr(r, "usable", is_bool, false);
  result->message = ValueOr(r, "message", is_string, std::string());
  result->initial = reader.SixOf("initial");
  result->estimate = reader.SixOf("estimate");
  result->solve.initial = result->initial;
  result->solve.estimate = result->estimate;
  result->solve.usable = result->usable;
  const json empty = json::object();
  const json sigma = ValueOr(r, "sigma", is_object, empty);
  const json determined = ValueOr(r, "determined", is_object, empty);
  const json advice = ValueOr(r, "advice", is_object, empty);
  for (int i = 0; i < 6; ++i) {
    const char* name = Extrinsics::ParameterName(i);
    const double s = ValueOr(sigma, name, is_number, -1.0);
    result->solve.covariance(i, i) = s >= 0 ? s * s : std::numeric_limits<double>::infinity();
    ParameterVerdict& v = result->solve.observability.parameters[i];
    v.determined = ValueOr(determined, name, is_bool, true);
    v.sigma = s >= 0 ? s : std::numeric_limits<double>::infinity();
    v.advice = ValueOr(advice, name, is_string, std::string());
  }
  result->solve.residuals_before.rms_m = ValueOr(r, "rms_before_m", is_number, 0.0);
  result->solve.residuals_after.rms_m = ValueOr(r, "rms_after_m", is_number, 0.0);
  result->solve.sigma0_m = ValueOr(r, "sigma0_m", is_number, 0.0);
  result->solve.point_count = reader.Has("points") ? reader.Size("points") : 0;
  result->solve.group_count = reader.Has("groups") ? reader.Size("groups") : 0;
  return result;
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
  json root = json::object();
  root["format"] = kFormat;
  root["version"] = kSessionVersion;
  root["manifest"] = session.manifest_path.toStdString();
  root["options"] = json_fields::Options(session.options);
  root["initial_extrinsics"] = Six(session.initial);
  json manual = json::object();
  manual["groups"] = json::array();
  manual["splits"] = json::array();
  for (const auto& g : session.manual.groups) manual["groups"].push_back(Refs(g));
  manual["excluded"] = Refs(session.manual.excluded);
  for (const auto& s : session.manual.splits) manual["splits"].push_back(Refs(s));
  root["manual_associations"] = manual;
  // A summary read from a version 1 file cannot be written as a full result: leave it out.
  if (session.result && !session.result_is_summary) {
    // The core's lossless form, as an object of this document.
    root["last_result"] = json::parse(CalibrationResultToJson(*session.result));
    if (session.trace) {
      json trace = json::array();
      for (const SolverTraceEntry& e : *session.trace) {
        trace.push_back(
            {{"round", e.outer_iteration}, {"iteration", json_fields::Iteration(e.iteration)}});
      }
      root["solver_trace"] = trace;
    }
  }
  if (session.profile) {
    root["profile"] = {{"a_east_m", Num(session.profile->a_m.x())},
                       {"a_north_m", Num(session.profile->a_m.y())},
                       {"b_east_m", Num(session.profile->b_m.x())},
                       {"b_north_m", Num(session.profile->b_m.y())},
                       {"width_m", Num(session.profile->width_m)}};
  }
  return root.dump(2) + "\n";
}

SessionFile SessionFromJson(const std::string& text, const std::string& source) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    throw Error(FileErrorMessage(source, static_cast<std::uint64_t>(e.byte),
                                 std::string("not valid JSON: ") + e.what()));
  } catch (const json::exception& e) {  // e.g. a number beyond the range of a double
    throw Error(FileErrorMessage(source, std::string("not valid JSON: ") + e.what()));
  }
  const auto format = root.is_object() ? root.find("format") : root.end();
  if (!root.is_object() || format == root.end() || !format->is_string() ||
      format->get<std::string>() != kFormat) {
    throw Error(FileErrorMessage(
        source, "not a boresight session (\"format\" is not \"" + std::string(kFormat) + "\")"));
  }
  const Reader reader(root, source, "");
  const int version = reader.Has("version") ? reader.Int("version") : 0;
  if (version < 1 || version > kSessionVersion) {
    throw Error(FileErrorMessage(source, "unsupported session version " + std::to_string(version) +
                                             " (this boresight-studio reads 1 to " +
                                             std::to_string(kSessionVersion) + ")"));
  }
  SessionFile session;
  session.manifest_path = QString::fromStdString(reader.String("manifest"));
  if (session.manifest_path.isEmpty()) reader.Fail("manifest", "is empty");
  session.options = reader.Options("options");
  session.initial = reader.SixOf("initial_extrinsics");
  if (reader.Has("manual_associations")) {
    const Reader manual = reader.Object("manual_associations");
    if (manual.Has("groups")) {
      const json& groups = manual.Array("groups");
      for (std::size_t i = 0; i < groups.size(); ++i) {
        session.manual.groups.push_back(
            ReadRefs(manual, groups[i], "groups[" + std::to_string(i) + "]"));
      }
    }
    if (manual.Has("excluded")) {
      session.manual.excluded = ReadRefs(manual, manual.Array("excluded"), "excluded");
    }
    if (manual.Has("splits")) {
      const json& splits = manual.Array("splits");
      for (std::size_t i = 0; i < splits.size(); ++i) {
        session.manual.splits.push_back(
            ReadRefs(manual, splits[i], "splits[" + std::to_string(i) + "]"));
      }
    }
  }
  if (reader.Has("last_result")) {
    const json& last = reader.Value("last_result");
    if (!last.is_object()) reader.Fail("last_result", "is not an object");
    if (version == 1) {
      session.result = ReadSummaryResult(last, source);
      session.result_is_summary = true;
    } else {
      session.result = std::make_shared<CalibrationResult>(
          CalibrationResultFromJson(last.dump(), source, "last_result"));
      if (reader.Has("solver_trace")) {
        auto trace = std::make_shared<SolverTrace>();
        reader.ForEach("solver_trace", [&](const Reader& item) {
          trace->push_back(
              {item.Int("round"), json_fields::ReadIteration(item.Object("iteration"))});
        });
        session.trace = trace;
      }
    }
  }
  if (reader.Has("profile")) {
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

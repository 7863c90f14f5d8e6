#include "ui/worker/session_worker.h"

#include <QDir>
#include <QElapsedTimer>
#include <QFileInfo>
#include <chrono>
#include <cmath>
#include <exception>

#include "core/util/error.h"

namespace boresight::ui {

namespace {

// Forwards core progress as queued signals, at most ~20 per second, and answers the core's
// cancellation polls for job `job` from the worker's highest cancelled job number.
class SignalProgress : public CalibrationObserver {
 public:
  SignalProgress(SessionWorker* worker, const std::atomic<int>* cancelled_through, int job)
      : worker_(worker), cancelled_through_(cancelled_through), job_(job) {
    timer_.start();
  }
  void Update(const std::string& stage, double fraction) override {
    if (stage != last_stage_ || timer_.elapsed() >= 50 || fraction >= 1.0) {
      last_stage_ = stage;
      timer_.restart();
      emit worker_->progress(job_, QString::fromStdString(stage), fraction);
    }
  }
  bool IsCancelRequested() const override { return cancelled_through_->load() >= job_; }
  void OnSolverIteration(int outer_iteration, const SolverIteration& iteration) override {
    trace_.push_back({outer_iteration, iteration});
    emit worker_->solverIteration(job_, outer_iteration, iteration);
  }
  void OnOuterIteration(const OuterIteration& iteration) override {
    emit worker_->outerIteration(job_, iteration);
  }
  SolverTrace TakeTrace() { return std::move(trace_); }

 private:
  SessionWorker* worker_;
  const std::atomic<int>* cancelled_through_;
  int job_;
  QElapsedTimer timer_;
  std::string last_stage_;
  SolverTrace trace_;
};

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TrajectorySamples SampleTrajectory(const Trajectory& trajectory) {
  TrajectorySamples out;
  if (trajectory.empty()) return out;
  out.start_time_gps_sow = trajectory.start_time();
  // About 10 samples per second is plenty for charts and the polyline.
  const std::size_t n = trajectory.size();
  const double rate = n / std::max(1e-3, trajectory.duration_s());
  const std::size_t step = std::max<std::size_t>(1, static_cast<std::size_t>(rate / 10.0));
  for (std::size_t i = 0; i < n; i += step) {
    out.time_s.push_back(trajectory.time(i) - out.start_time_gps_sow);
    out.heading_deg.push_back(RadToDeg(WrapAngleRad(trajectory.heading_rad(i))));
    out.height_m.push_back(trajectory.height_m(i));
    out.position_local_m.push_back(trajectory.position_in_local_m(i));
  }
  return out;
}

// Cancels a strip QA request once a newer one is made.
class SupersededCheck : public ProgressSink {
 public:
  SupersededCheck(const std::atomic<int>* latest, int id) : latest_(latest), id_(id) {}
  void Update(const std::string&, double) override {}
  bool IsCancelRequested() const override { return latest_->load() > id_; }

 private:
  const std::atomic<int>* latest_;
  int id_;
};

}  // namespace

SessionWorker::SessionWorker() = default;

void SessionWorker::Cancel(int job) {
  int seen = cancelled_through_.load();
  while (seen < job && !cancelled_through_.compare_exchange_weak(seen, job)) {
  }
}

void SessionWorker::Load(const LoadRequest& request) {
  SignalProgress sink(this, &cancelled_through_, request.job);
  const auto start = std::chrono::steady_clock::now();
  try {
    if (sink.IsCancelRequested()) throw Cancelled();  // cancelled while queued: not run
    request.options.Check();
    if (request.simulate_if_missing && !QFileInfo::exists(request.manifest_path)) {
      const QString dir = QFileInfo(request.manifest_path).absolutePath();
      sink.Update("simulating the demo flight", 0.0);
      SimulateFlight(request.simulation, dir.toStdString(), &sink);
      if (!QFileInfo::exists(request.manifest_path)) {
        throw Error("the simulator wrote no " + request.manifest_path.toStdString());
      }
    }
    auto flight_data = std::make_shared<LoadedFlight>();
    flight_data->manifest_path = request.manifest_path;
    // The CLI's stages up to the line clouds, streaming the whole recording once.
    auto prepared = std::make_shared<const PreparedFlight>(PrepareFlightFile(
        request.manifest_path.toStdString(), request.options, request.load, &sink));
    if (sink.IsCancelRequested()) throw Cancelled();
    if (prepared->segmentation.lines.empty()) {
      throw Error("no flight line found in " + request.manifest_path.toStdString() +
                  ": the trajectory has no stretch of steady heading and height. Check the "
                  "trajectory file, or relax the segmentation options.");
    }
    if (prepared->lines.size() < 2) {
      throw Error("only " + std::to_string(prepared->lines.size()) +
                  " flight line(s) with LiDAR points in " + request.manifest_path.toStdString() +
                  "; at least two are needed. Check the LiDAR time offset in the manifest, or "
                  "relax the segmentation options.");
    }
    flight_data->name = prepared->manifest.name;
    flight_data->manifest_extrinsics = prepared->manifest.initial_body_from_lidar;
    flight_data->raw_points = prepared->load.points_kept;
    flight_data->trajectory = SampleTrajectory(*prepared->trajectory);
    flight_data->segmentation = prepared->segmentation;
    flight_data->inputs = prepared->inputs;
    flight_data->timings = prepared->timings;
    // The clouds live in (and keep alive) the prepared flight.
    flight_data->clouds =
        std::shared_ptr<const std::vector<LineCloud>>(prepared, &prepared->clouds);
    flight_data->prepared = std::move(prepared);
    flight_data->seconds = Seconds(start);
    emit loaded(request.job, flight_data);
  } catch (const Cancelled&) {
    emit cancelled(request.job, tr("Loading"));
  } catch (const std::exception& e) {
    emit failed(request.job, tr("Loading %1").arg(QFileInfo(request.manifest_path).fileName()),
                QString::fromStdString(e.what()));
  }
}

void SessionWorker::Detect(const DetectRequest& request) {
  SignalProgress sink(this, &cancelled_through_, request.job);
  const auto start = std::chrono::steady_clock::now();
  try {
    if (sink.IsCancelRequested()) throw Cancelled();  // cancelled while queued: not run
    request.options.Check();
    // As the calibration's first round (manual decisions name planes of whole lines).
    PipelineOptions options = request.options;
    if (request.whole_lines) options.beam_groups = 1;
    RoundPlanes round;
    std::string note;
    try {
      round =
          DetectRoundPlanes(*request.clouds, request.extrinsics, options, 0, request.manual, &sink);
    } catch (const Error& e) {
      if (request.manual.empty()) throw;
      // Manual references to planes that no longer exist (other options or extrinsics): keep
      // the automatic association, still per whole line where the user picks planes, and tell
      // the user.
      options.beam_groups = 1;
      round = DetectRoundPlanes(*request.clouds, request.extrinsics, options, 0, {}, &sink);
      note = std::string("Your manual plane associations were not applied: ") + e.what() +
             ". Clear them (Planes > Clear manual decisions) or pick the planes again.";
    }
    auto set = std::make_shared<PlaneSet>();
    set->extrinsics = request.extrinsics;
    set->beam_split = round.beam_split;
    set->beam_groups = round.beam_split ? options.beam_groups : 1;
    set->flight_line_of = std::move(round.split.flight_line_of);
    set->beam_group_of = std::move(round.split.beam_group_of);
    set->association_flight_line_of = std::move(round.association_flight_line_of);
    set->detection = round.detection;
    set->association_options = round.association_options;
    set->detections = std::move(round.detections);
    set->planes = std::move(round.planes);
    set->association = std::move(round.association);
    set->note = note;
    set->seconds = Seconds(start);
    emit detected(request.job, set);
  } catch (const Cancelled&) {
    emit cancelled(request.job, tr("Plane detection"));
  } catch (const std::exception& e) {
    emit failed(request.job, tr("Plane detection"), QString::fromStdString(e.what()));
  }
}

void SessionWorker::Calibrate(const CalibrateRequest& request) {
  SignalProgress sink(this, &cancelled_through_, request.job);
  try {
    if (sink.IsCancelRequested()) throw Cancelled();  // cancelled while queued: not run
    auto result = std::make_shared<CalibrationResult>(CalibratePreparedFlight(
        *request.flight, request.initial, request.options, request.manual, &sink));
    if (sink.IsCancelRequested() && result->solve.cancelled) {
      emit cancelled(request.job, tr("Calibration"));
      return;
    }
    emit calibrated(request.job, result, std::make_shared<const SolverTrace>(sink.TakeTrace()));
  } catch (const Cancelled&) {
    emit cancelled(request.job, tr("Calibration"));
  } catch (const std::exception& e) {
    emit failed(request.job, tr("Calibration"), QString::fromStdString(e.what()));
  }
}

void SessionWorker::ExportPoints(const ExportPointsRequest& request) {
  SignalProgress sink(this, &cancelled_through_, request.job);
  try {
    if (sink.IsCancelRequested()) throw Cancelled();  // cancelled while queued: not run
    const ExportResult result =
        ExportFlight(request.manifest_path.toStdString(), request.body_from_lidar,
                     request.lidar_time_offset_s, request.options, &sink);
    emit pointsExported(request.job, QString::fromStdString(result.BriefReport()));
  } catch (const Cancelled&) {
    emit cancelled(request.job, tr("Exporting points"));
  } catch (const std::exception& e) {
    emit failed(request.job, tr("Exporting points"), QString::fromStdString(e.what()));
  }
}

void SessionWorker::ComputeStripQa(const StripQaRequest& request) {
  SupersededCheck check(&latest_strip_qa_, request.id);
  try {
    if (check.IsCancelRequested()) return;
    if (!request.clouds) throw Error("no flight is open");
    auto result = std::make_shared<StripQaResult>();
    result->id = request.id;
    result->has_calibrated = request.has_calibrated;
    const Rigid3d initial = request.initial.ToBodyFromLidar();
    const Rigid3d calibrated = request.calibrated.ToBodyFromLidar();
    // The calibrated points are posed at the calibrated time offset, a line at a time.
    const double correction_s = request.time_offset_correction_s;
    if (request.compute_map) {
      const auto start = std::chrono::steady_clock::now();
      // After calibration, "before" is measured on the calibrated map's planar cells (the
      // same ground; see core/qa/strip_difference.h).
      if (request.has_calibrated) {
        result->map_calibrated =
            std::make_shared<const StripDifferenceMap>(ComputeStripDifferenceMap(
                *request.clouds, calibrated, request.map_options, &check, nullptr, correction_s));
      }
      result->map_initial = std::make_shared<const StripDifferenceMap>(ComputeStripDifferenceMap(
          *request.clouds, initial, request.map_options, &check, result->map_calibrated.get()));
      result->map_seconds = Seconds(start);
    }
    if (request.compute_profile && request.section.Valid()) {
      const auto start = std::chrono::steady_clock::now();
      result->profile_initial = std::make_shared<const Profile>(ExtractProfile(
          *request.clouds, initial, request.section, request.profile_options, &check));
      if (request.has_calibrated) {
        result->profile_calibrated = std::make_shared<const Profile>(
            ExtractProfile(*request.clouds, calibrated, request.section, request.profile_options,
                           &check, correction_s));
      }
      result->profile_seconds = Seconds(start);
    }
    emit stripQaComputed(result);
  } catch (const Cancelled&) {
    // Superseded: the newer request answers.
  } catch (const std::exception& e) {
    emit stripQaFailed(request.id, QString::fromStdString(e.what()));
  }
}

}  // namespace boresight::ui

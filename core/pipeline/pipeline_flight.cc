// The stages that read a flight (core/flight/flight.h): in memory (a loaded Flight) or
// streamed from its files; and the peak memory per stage.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <utility>

#include "core/flight/flight.h"
#include "core/pipeline/pipeline.h"
#include "core/pipeline/pipeline_internal.h"
#include "core/util/error.h"

namespace boresight {
namespace {

// FlightInputs on a thread of its own. Leaving the scope without Get (an error, Cancel) stops
// the hashing within 64 KiB and waits for it.
class InputsInBackground {
 public:
  explicit InputsInBackground(const FlightManifest& manifest)
      : result_(std::async(std::launch::async,
                           [this, manifest] { return FlightInputs(manifest, &stop_); })) {}
  InputsInBackground(const InputsInBackground&) = delete;
  InputsInBackground& operator=(const InputsInBackground&) = delete;
  ~InputsInBackground() {
    stop_ = true;
    if (result_.valid()) result_.wait();
  }
  std::vector<InputFile> Get() { return result_.get(); }

 private:
  std::atomic<bool> stop_{false};
  std::future<std::vector<InputFile>> result_;
};

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

auto TimeOf(const Flight& flight) {
  return [&flight](std::size_t i) { return flight.points[i].time_gps_sow; };
}

// Forwards everything to the caller's observer (which may be null) and splits the process's
// peak resident memory by stage: the stages this file runs are started with Start(); those of
// RunCalibrationOnClouds are recognised from its progress ("detecting planes", "associating
// planes", "solving", and "report" after each round). A stage that raised the process's peak
// (VmHWM) gets that peak, exactly; another, the largest resident size sampled every
// kSampleInterval while it ran. The kernel's peak is never reset, so that a whole-process
// measurement (/usr/bin/time, the shell's) sees the run's peak: resetting it per stage had
// hidden the run's peak from them (a ten-minute flight's 1787 MiB read as 1640). Thread-safe
// (plane detection reports from several threads).
class StageMemoryObserver : public CalibrationObserver {
 public:
  explicit StageMemoryObserver(CalibrationObserver* inner)
      : inner_(inner), sampler_([this] { Sample(); }) {}
  ~StageMemoryObserver() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    sampler_.join();
  }
  StageMemoryObserver(const StageMemoryObserver&) = delete;
  StageMemoryObserver& operator=(const StageMemoryObserver&) = delete;

  void Update(const std::string& stage, double fraction) override {
    if (stage.find("detecting planes") != std::string::npos) {
      Start("detect planes");
    } else if (stage.rfind("associating planes", 0) == 0) {
      Start("associate");
    } else if (stage.rfind("solving", 0) == 0) {
      Start("solve");
    } else if (stage.rfind("information floor", 0) == 0) {
      Start("information floor");
    } else if (stage.rfind("split test", 0) == 0) {
      Start("split test");
    } else if (stage.rfind("reporting", 0) == 0) {
      Start("report");
    }
    if (inner_ != nullptr) inner_->Update(stage, fraction);
  }
  bool IsCancelRequested() const override {
    return inner_ != nullptr && inner_->IsCancelRequested();
  }
  void OnSolverIteration(int outer_iteration, const SolverIteration& iteration) override {
    if (inner_ != nullptr) inner_->OnSolverIteration(outer_iteration, iteration);
  }
  void OnOuterIteration(const OuterIteration& iteration) override {
    Start("report");  // until the next round's detection starts
    if (inner_ != nullptr) inner_->OnOuterIteration(iteration);
  }
  void OnLines(const std::vector<FlightLine>& lines) override {
    if (inner_ != nullptr) inner_->OnLines(lines);
  }

  // Ends the current stage and starts `stage` (no-op if it is the current one).
  void Start(const std::string& stage) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stage == current_) return;
    EndLocked();
    current_ = stage;
    peak_at_start_ = PeakRssBytes();
    sampled_ = ResidentBytes();
  }
  void End() {
    std::lock_guard<std::mutex> lock(mutex_);
    EndLocked();
    current_.clear();
  }
  // Fills peak_rss_bytes of the timings whose stages were measured.
  void FillPeaks(std::vector<StageTiming>* timings) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (StageTiming& t : *timings) {
      const auto it = peaks_.find(t.stage);
      if (it != peaks_.end()) t.peak_rss_bytes = it->second;
    }
  }

 private:
  static constexpr std::chrono::milliseconds kSampleInterval{10};

  void EndLocked() {
    if (current_.empty()) return;
    const std::uint64_t process_peak = PeakRssBytes();
    const std::uint64_t stage_peak =
        process_peak > peak_at_start_ ? process_peak : std::max(sampled_, ResidentBytes());
    std::uint64_t& peak = peaks_[current_];
    peak = std::max(peak, stage_peak);
  }
  void Sample() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!wake_.wait_for(lock, kSampleInterval, [this] { return stop_; })) {
      if (!current_.empty()) sampled_ = std::max(sampled_, ResidentBytes());
    }
  }

  CalibrationObserver* inner_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::string current_;
  std::uint64_t peak_at_start_ = 0;  // the process's peak as the current stage started
  std::uint64_t sampled_ = 0;        // the largest resident size sampled in the current stage
  bool stop_ = false;
  std::map<std::string, std::uint64_t> peaks_;
  std::thread sampler_;  // last: it starts once the rest is built
};

// Everything after the lines are known, shared by the in-memory and the streaming path: the
// verdict for too few lines, else `build_clouds` (the clouds of `lines`, in their order) and
// RunCalibrationOnClouds. `timings` (the stages so far, and any `build_clouds` adds) come first
// in the result's timings.
// The clouds of the lines and of the turns between them.
struct FlightClouds {
  std::vector<LineCloud> lines;
  std::vector<LineCloud> turns;
};

// The clouds' point counts and bytes in `summary` (its streaming fields are left alone).
void SummariseClouds(const std::vector<LineCloud>& clouds, LineCloudSummary* summary) {
  summary->raw_points = summary->kept_points = summary->bytes = 0;
  for (const LineCloud& c : clouds) {
    summary->raw_points += c.raw_point_count;
    summary->kept_points += c.points.size();
    summary->bytes += LineCloudBytes(c);
  }
}

CalibrationResult CalibrateLines(const FlightManifest& manifest,
                                 const SegmentationResult& segmentation,
                                 const std::vector<FlightLine>& lines,
                                 const std::function<FlightClouds()>& build_clouds,
                                 std::vector<StageTiming>* timings, LineCloudSummary* summary,
                                 std::vector<InputFile> inputs, const PipelineOptions& options,
                                 const ManualAssociations& manual, StageMemoryObserver* observer) {
  CalibrationResult result;
  if (lines.size() < 2) {
    observer->End();
    result.options = options;
    result.initial = manifest.initial_body_from_lidar;
    result.estimate = result.initial;
    result.lines = segmentation.lines;
    result.inputs = std::move(inputs);
    result.flight_name = manifest.name;
    result.message = "the flight has " + std::to_string(lines.size()) +
                     " usable flight lines (steady heading and height, with LiDAR points); at "
                     "least two are needed. Trajectory: " +
                     std::to_string(segmentation.record_count) + " records";
    result.timings = *timings;
    result.line_clouds = *summary;
    observer->FillPeaks(&result.timings);
    return result;
  }
  FlightClouds built = build_clouds();
  std::vector<LineCloud>& clouds = built.lines;
  SummariseClouds(clouds, summary);
  observer->Start("detect planes");  // includes splitting the clouds by beam
  result = RunCalibrationOnClouds(std::move(clouds), manifest.initial_body_from_lidar,
                                  detail::WithTrajectoryQuality(manifest.trajectory, options),
                                  manual, observer, std::move(built.turns));
  observer->End();
  result.lines = lines;
  result.inputs = std::move(inputs);
  result.flight_name = manifest.name;
  result.timings.insert(result.timings.begin(), timings->begin(), timings->end());
  result.line_clouds = *summary;
  observer->FillPeaks(&result.timings);
  return result;
}

// What names the flight's initial values in errors: its manifest file, when it has one.
std::string ManifestName(const Flight& flight) {
  return flight.manifest.manifest_path.empty() ? "flight manifest" : flight.manifest.manifest_path;
}

}  // namespace

std::uint64_t PeakRssBytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) != 0) continue;
    std::istringstream fields(line.substr(6));
    std::uint64_t kib = 0;
    fields >> kib;
    return kib * 1024;
  }
  return 0;
}

std::uint64_t ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  std::uint64_t pages = 0, resident = 0;
  if (!(statm >> pages >> resident)) return 0;
  return resident * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
}

bool ResetPeakRss() {
  std::ofstream clear_refs("/proc/self/clear_refs");
  if (!clear_refs) return false;
  clear_refs << "5";  // 5: reset the peak resident set size to the current one
  clear_refs.flush();
  return static_cast<bool>(clear_refs);
}

void CheckInitialExtrinsics(const Extrinsics& initial, const std::string& source) {
  for (int i = 0; i < 6; ++i) {
    const std::string problem = InitialExtrinsicProblem(i, initial[i]);
    if (!problem.empty()) {
      throw Error(source + ": key 'initial_body_from_lidar." + Extrinsics::ParameterName(i) +
                  "': " + problem);
    }
  }
}

SegmentationResult SegmentFlight(const Flight& flight, const SegmentationOptions& options) {
  SegmentationResult result = SegmentFlightLines(flight.trajectory.records(), options);
  CountPointsPerLine(flight.points.size(), TimeOf(flight), &result.lines);
  return result;
}

void AttachTrajectory(const std::shared_ptr<const Trajectory>& trajectory,
                      double lidar_time_offset_s, std::vector<LineCloud>* clouds) {
  for (LineCloud& c : *clouds) {
    c.trajectory = trajectory;
    c.lidar_time_offset_s = lidar_time_offset_s;
    c.time_offset_correction_s = 0.0;
  }
}

std::vector<LineCloud> BuildLineClouds(const Flight& flight, const std::vector<FlightLine>& lines,
                                       const LineCloudOptions& options, ProgressSink* progress,
                                       std::shared_ptr<const Trajectory> trajectory) {
  options.Check();
  CheckInitialExtrinsics(flight.manifest.initial_body_from_lidar, ManifestName(flight));
  std::vector<LineCloud> clouds;
  const Rigid3d initial = flight.manifest.initial_body_from_lidar.ToBodyFromLidar();
  for (std::size_t l = 0; l < lines.size(); ++l) {
    if (progress != nullptr) {
      if (progress->IsCancelRequested()) throw Cancelled{};
      progress->Update("building line clouds", static_cast<double>(l) / lines.size());
    }
    const IndexRange range = PointRangeOfLine(flight.points.size(), TimeOf(flight), lines[l]);
    Trajectory::Cursor cursor(flight.trajectory);
    const PoseAtTime pose = [&cursor](double t) { return cursor.LocalPoseAt(t); };
    const LidarPoint* base = flight.points.data();
    clouds.push_back(BuildLineCloud(lines[l], base + range.begin, base + range.end, pose, initial,
                                    options, progress));
  }
  if (trajectory == nullptr) trajectory = std::make_shared<const Trajectory>(flight.trajectory);
  AttachTrajectory(trajectory, flight.manifest.lidar_time_offset_s, &clouds);
  return clouds;
}

CalibrationResult RunCalibration(const Flight& flight, const PipelineOptions& options,
                                 const ManualAssociations& manual, CalibrationObserver* observer) {
  options.Check();
  CheckInitialExtrinsics(flight.manifest.initial_body_from_lidar, ManifestName(flight));
  StageMemoryObserver memory(observer);
  std::vector<InputFile> inputs = FlightInputs(flight);
  std::vector<StageTiming> timings;

  memory.Start("segment lines");
  auto t0 = Clock::now();
  memory.Update("segmenting flight lines", -1);
  SegmentationResult segmentation = SegmentFlight(flight, options.segmentation);
  std::vector<FlightLine> lines;
  for (const FlightLine& l : segmentation.lines) {
    if (l.point_count > 0) lines.push_back(l);
  }
  timings.push_back({"segment lines", SecondsSince(t0)});
  memory.OnLines(lines);
  LineCloudSummary summary;
  CalibrationResult result = CalibrateLines(
      flight.manifest, segmentation, lines,
      [&]() {
        memory.Start("build line clouds");
        const auto t1 = Clock::now();
        FlightClouds clouds;
        const auto trajectory = std::make_shared<const Trajectory>(flight.trajectory);
        clouds.lines = BuildLineClouds(flight, lines, options.line_cloud, &memory, trajectory);
        if (options.sampling.turn_points) {
          clouds.turns =
              BuildLineClouds(flight, TurnsBetween(lines, options.sampling.turn_max_duration_s),
                              options.line_cloud, &memory, trajectory);
        }
        timings.push_back({"build line clouds", SecondsSince(t1)});
        return clouds;
      },
      &timings, &summary, std::move(inputs), options, manual, &memory);
  // The clock check LoadFlight made (as CalibratePreparedFlight reports the streamed one's).
  if (!flight.stats.lidar.gps_fixes.empty())
    result.lidar_clock_check = flight.stats.gps_fixes.BriefReport();
  return result;
}

PreparedFlight PrepareFlightFile(const std::string& manifest_path, const PipelineOptions& options,
                                 const LoadFlightOptions& load, CalibrationObserver* observer) {
  options.Check();
  load.Check();
  Require(load.max_points == 0,
          "the streaming calibration keeps one point per voxel and takes no point budget "
          "(LoadFlightOptions.max_points must be 0); use decimation, or LoadFlight + "
          "RunCalibration");
  StageMemoryObserver memory(observer);
  PreparedFlight out;

  memory.Start("read trajectory");
  auto t0 = Clock::now();
  Flight flight = LoadFlightWithoutPoints(manifest_path, load, &memory);
  CheckInitialExtrinsics(flight.manifest.initial_body_from_lidar, ManifestName(flight));
  out.timings.push_back({"read trajectory", SecondsSince(t0)});
  // The files' SHA-256 on a thread of its own while the LiDAR pass runs (a whole read of the
  // recording, 1.3 s of `recommended`'s 31 s when it came first).
  InputsInBackground hashing(flight.manifest);

  memory.Start("segment lines");
  t0 = Clock::now();
  memory.Update("segmenting flight lines", -1);
  out.segmentation = SegmentFlightLines(flight.trajectory.records(), options.segmentation);
  out.timings.push_back({"segment lines", SecondsSince(t0)});

  // One pass over the LiDAR recording builds every line's cloud.
  memory.Start("build line clouds");
  t0 = Clock::now();
  Trajectory::Cursor cursor(flight.trajectory);
  // The lines and the turns between them, in time order, built in the same pass.
  std::vector<FlightLine> spans = out.segmentation.lines;
  if (options.sampling.turn_points) {
    const std::vector<FlightLine> turns =
        TurnsBetween(out.segmentation.lines, options.sampling.turn_max_duration_s);
    spans.insert(spans.end(), turns.begin(), turns.end());
    std::sort(spans.begin(), spans.end(), [](const FlightLine& a, const FlightLine& b) {
      return a.begin_time_gps_sow < b.begin_time_gps_sow;
    });
  }
  LineCloudBuilder builder(
      spans, [&cursor](double t) { return cursor.LocalPoseAt(t); },
      flight.manifest.initial_body_from_lidar.ToBodyFromLidar(), options.line_cloud);
  builder.PoseOnThreads([&flight] {
    return PoseAtTime([cursor = Trajectory::Cursor(flight.trajectory)](double t) mutable {
      return cursor.LocalPoseAt(t);
    });
  });
  LineCloudSummary& summary = out.line_clouds;
  // Posing and thinning on a worker while the reader decodes: the two overlap on two cores.
  out.load = StreamFlightPointsOnWorker(
      flight.manifest, flight.trajectory, load,
      [&](const LidarPoints& points) {
        builder.Add(points.data(), points.data() + points.size());
        summary.build_peak_bytes =
            std::max<std::uint64_t>(summary.build_peak_bytes, builder.BytesUsed());
        const auto earliest = std::min_element(points.begin(), points.end(),
                                               [](const LidarPoint& a, const LidarPoint& b) {
                                                 return a.time_gps_sow < b.time_gps_sow;
                                               });
        builder.FinishLinesBefore(earliest->time_gps_sow - kStreamLineFinishLagS);
      },
      &memory);
  summary.late_points = builder.late_points();
  std::vector<LineCloud> all_clouds = builder.Finish();
  // The lines with points, as RunCalibration keeps them.
  for (std::size_t i = 0; i < all_clouds.size(); ++i) {
    if (IsTurnId(all_clouds[i].line.id)) {
      if (!all_clouds[i].points.empty()) out.turn_clouds.push_back(std::move(all_clouds[i]));
      continue;
    }
    FlightLine& line = out.segmentation.lines[static_cast<std::size_t>(all_clouds[i].line.id)];
    line.point_count = all_clouds[i].raw_point_count;
    if (all_clouds[i].raw_point_count == 0) continue;
    out.lines.push_back(line);
    out.clouds.push_back(std::move(all_clouds[i]));
  }
  all_clouds.clear();
  SummariseClouds(out.clouds, &summary);
  out.trajectory = std::make_shared<const Trajectory>(std::move(flight.trajectory));
  AttachTrajectory(out.trajectory, flight.manifest.lidar_time_offset_s, &out.clouds);
  AttachTrajectory(out.trajectory, flight.manifest.lidar_time_offset_s, &out.turn_clouds);
  out.manifest = std::move(flight.manifest);
  out.inputs = hashing.Get();
  out.timings.push_back({"build line clouds", SecondsSince(t0)});
  memory.End();
  memory.FillPeaks(&out.timings);
  memory.OnLines(out.lines);
  return out;
}

CalibrationResult CalibratePreparedFlight(const PreparedFlight& flight, const Extrinsics& initial,
                                          const PipelineOptions& options,
                                          const ManualAssociations& manual,
                                          CalibrationObserver* observer) {
  PreparedFlight copy = flight;
  return CalibratePreparedFlight(std::move(copy), initial, options, manual, observer);
}

CalibrationResult CalibratePreparedFlight(PreparedFlight&& flight, const Extrinsics& initial,
                                          const PipelineOptions& options,
                                          const ManualAssociations& manual,
                                          CalibrationObserver* observer) {
  options.Check();
  CheckInitialExtrinsics(initial, flight.manifest.manifest_path.empty()
                                      ? std::string("initial extrinsics")
                                      : flight.manifest.manifest_path);
  StageMemoryObserver memory(observer);
  FlightManifest manifest = flight.manifest;
  manifest.initial_body_from_lidar = initial;
  std::vector<StageTiming> timings = flight.timings;
  LineCloudSummary summary = flight.line_clouds;
  CalibrationResult result = CalibrateLines(
      manifest, flight.segmentation, flight.lines,
      [&flight]() {
        return FlightClouds{std::move(flight.clouds), std::move(flight.turn_clouds)};
      },
      &timings, &summary, std::move(flight.inputs), options, manual, &memory);
  if (!flight.load.lidar.gps_fixes.empty()) {
    result.lidar_clock_check = flight.load.gps_fixes.BriefReport();
  }
  return result;
}

CalibrationResult CalibrateFlightFile(const std::string& manifest_path,
                                      const PipelineOptions& options, const LoadFlightOptions& load,
                                      const ManualAssociations& manual,
                                      CalibrationObserver* observer) {
  PreparedFlight flight = PrepareFlightFile(manifest_path, options, load, observer);
  const Extrinsics initial = flight.manifest.initial_body_from_lidar;
  return CalibratePreparedFlight(std::move(flight), initial, options, manual, observer);
}

namespace detail {

// The manifest's error is the trajectory correction's prior, and an error of 0 turns it off
// (solver.trajectory_correction = false in the options turns it off whatever the manifest says).
PipelineOptions WithTrajectoryQuality(const TrajectorySource& trajectory, PipelineOptions options) {
  if (!options.trajectory_prior_from_manifest) return options;
  if (trajectory.position_error_sigma_m >= 0) {
    options.solver.trajectory_correction =
        options.solver.trajectory_correction && trajectory.position_error_sigma_m > 0;
    if (trajectory.position_error_sigma_m > 0)
      options.solver.trajectory_sigma_m = trajectory.position_error_sigma_m;
  }
  if (trajectory.position_error_correlation_time_s > 0)
    options.solver.trajectory_correlation_time_s = trajectory.position_error_correlation_time_s;
  return options;
}

}  // namespace detail

}  // namespace boresight

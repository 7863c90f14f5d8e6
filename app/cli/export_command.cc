// boresight export: the flight's points georeferenced with a calibration, one file per line.
#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>

#include "app/cli/commands.h"
#include "app/cli/interrupts.h"
#include "core/pipeline/calibration_io.h"
#include "core/pipeline/point_export.h"
#include "core/util/error.h"

namespace boresight::cli {
namespace {

// Prints the stage and percentage to stderr every few seconds; cancels on a signal.
class ExportProgress : public ProgressSink {
 public:
  void Update(const std::string& stage, double fraction) override {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    if (stage == last_stage_ && fraction < 1.0 && now - last_print_ < std::chrono::seconds(2)) {
      return;
    }
    last_stage_ = stage;
    last_print_ = now;
    if (fraction >= 0) {
      std::fprintf(stderr, "  %s (%.0f%%)\n", stage.c_str(), 100.0 * fraction);
    } else {
      std::fprintf(stderr, "  %s\n", stage.c_str());
    }
  }
  bool IsCancelRequested() const override { return InterruptSignal() != 0; }

 private:
  std::mutex mutex_;
  std::string last_stage_;
  std::chrono::steady_clock::time_point last_print_;
};

}  // namespace

void AddExportCommand(CLI::App& app, int* exit_code) {
  auto* sub = app.add_subcommand(
      "export",
      "Write the flight's points georeferenced with a calibration, one file per flight line");
  struct Args {
    std::string manifest;
    std::string calibration;
    std::string out_dir;
    std::string format = "las";
    std::string crs;
    std::uint64_t decimation = 1;
    bool with_turns = false;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("flight", args->manifest,
                  "flight manifest (flight.yaml, or the folder holding it)")
      ->required();
  sub->add_option("--calibration", args->calibration,
                  "calibration.yaml from boresight calibrate (its extrinsics, time offset and "
                  "flight-line options are used)")
      ->required();
  sub->add_option("--out", args->out_dir, "output folder (created if missing)")->required();
  sub->add_option("--format", args->format, "las (LAS 1.4 point format 6), pcd or ply")
      ->check(CLI::IsMember({"las", "pcd", "ply"}));
  sub->add_option("--crs", args->crs,
                  "output CRS, EPSG:NNNNN (WGS 84 UTM zones, 4326, 4979, 4978); default the "
                  "UTM zone of the flight");
  sub->add_option("--decimation", args->decimation, "write every n-th point");
  sub->add_flag("--with-turns", args->with_turns,
                "also write the points between the lines (turn_NN files: before line NN)");
  sub->callback([args, exit_code] {
    const CalibrationFile calibration = ReadCalibrationYaml(args->calibration);
    ExportOptions options;
    options.out_dir = args->out_dir;
    options.format = args->format;
    options.load.decimation = args->decimation;
    options.include_turns = args->with_turns;
    options.segmentation = calibration.options.segmentation;
    if (!args->crs.empty() && !Crs::ParseEpsgText(args->crs, &options.epsg)) {
      throw Error("--crs: '" + args->crs + "' is not of the form EPSG:NNNNN");
    }
    options.Check();
    InstallInterruptHandlers();
    ExportProgress progress;
    std::fprintf(stderr, "boresight export: %s with %s\n", args->manifest.c_str(),
                 args->calibration.c_str());
    ExportResult result;
    try {
      result = ExportFlight(args->manifest, calibration.body_from_lidar,
                            calibration.time.lidar_time_offset_s, options, &progress);
    } catch (const Cancelled&) {
      std::fprintf(stderr,
                   "boresight export: stopped by %s; the lines completed before are in %s, no "
                   "partial file was left.\n",
                   SignalName(InterruptSignal()), args->out_dir.c_str());
      *exit_code = 128 + InterruptSignal();
      return;
    }
    for (const ExportedFile& f : result.files) {
      std::printf("line %d: %llu points -> %s\n", f.line_id,
                  static_cast<unsigned long long>(f.points), f.path.c_str());
    }
    std::printf("%s\n", result.BriefReport().c_str());
    *exit_code = 0;
  });
}

}  // namespace boresight::cli

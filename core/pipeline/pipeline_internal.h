#pragma once
// Helpers shared by the pipeline's source files (not part of its interface).

#include <Eigen/Geometry>
#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/pipeline/pipeline.h"

namespace boresight::detail {

// Wall time since construction, s.
class Stopwatch {
 public:
  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// Whether the round detects in beam groups (see PipelineOptions::beam_groups).
bool BeamSplitInRound(const PipelineOptions& options, int round, bool split_allowed);
// One round's planes, for DetectRoundPlanes and the controller alike (pipeline_planes.cc).
// `split_allowed`: the run has no manual decisions (they name planes of whole lines). With
// `previous` (a later round of a run with manual decisions), `*manual` names the previous
// round's planes and is first translated to the new ones (and left translated).
RoundPlanes FindRoundPlanes(const std::vector<LineCloud>& clouds, const Extrinsics& extrinsics,
                            const PipelineOptions& options, int round, bool split_allowed,
                            ManualAssociations* manual, const std::vector<DetectedPlane>* previous,
                            ProgressSink* progress);

// The cloud of flight line `line_id`; throws Error when there is none.
const LineCloud& CloudOfLine(const std::vector<LineCloud>& clouds, int line_id);
// The planes by (line id, plane index).
std::map<PlaneRef, const DetectedPlane*> PlaneIndex(const std::vector<DetectedPlane>& planes);

// One point of `cloud` for the solver, with the body's motion at its time when the cloud has
// a trajectory.
SolverPoint ToSolverPoint(const LineCloud& cloud, const PosedPoint& p, int group, int line);
// Per group, the box of its points georeferenced with `extrinsics`, grown by
// kTurnPointBoxMarginM.
std::vector<Eigen::AlignedBox3d> GroupBoxes(const std::vector<SolverPoint>& points,
                                            std::size_t group_count, const Extrinsics& extrinsics);
// Per group, the indices of `cloud`'s points inside its box and within `max_distance_m` of
// its plane (the nearest such plane when several), georeferenced with `extrinsics`; on
// `threads` threads (0: one per core, at most 4), the same lists for any count. With
// `distances_m`, each listed point's distance to its plane as well (m), list by list.
std::vector<std::vector<std::uint32_t>> PointsOnGroups(
    const LineCloud& cloud, const std::vector<Eigen::AlignedBox3d>& boxes,
    const std::vector<Eigen::Vector4d>& planes, const Extrinsics& extrinsics, double max_distance_m,
    int threads = 0, std::vector<std::vector<double>>* distances_m = nullptr);

// The turns' points on the groups' planes of a solver input (its line points set the groups'
// boxes), before any cap: per turn, per group, the point indices and their distances to the
// plane (m), all within max_distance_m.
struct TurnMatches {
  double max_distance_m = 0.0;
  std::vector<std::vector<std::vector<std::uint32_t>>> indices;  // [turn][group]
  std::vector<std::vector<std::vector<double>>> distances_m;     // the same shape
  // The matches a smaller gate would have made, the same lists as matching anew.
  TurnMatches Within(double max_distance_m) const;
};
TurnMatches MatchTurnPoints(const std::vector<LineCloud>& turns, const Extrinsics& extrinsics,
                            const SamplingOptions& options, double max_distance_m,
                            const SolverInput& input, int threads = 0);
// Adds the matched points to `input`, at most SamplingOptions::max_points_per_plane per turn
// and group, evenly spread; returns how many.
std::size_t AddMatchedTurnPoints(const std::vector<LineCloud>& turns, const TurnMatches& matches,
                                 const SamplingOptions& options, SolverInput* input,
                                 int threads = 0);

// A number as GetPipelineOption writes it ("0.070000000000000007") in the shortest text that
// reads back as the same double ("0.07"); integers and other text as they are.
std::string ShortestNumberText(const std::string& text);

// The options with the trajectory's stated slow position error, when the manifest states it
// and options.trajectory_prior_from_manifest (pipeline_flight.cc).
PipelineOptions WithTrajectoryQuality(const TrajectorySource& trajectory, PipelineOptions options);

}  // namespace boresight::detail

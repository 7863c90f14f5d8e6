// The repeatability check (SplitTest): the last solve's points cut in two halves per line,
// solved apart.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <vector>

#include "core/pipeline/pipeline.h"
#include "core/pipeline/pipeline_internal.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace boresight {
namespace {

// A plane needs three points; a group with fewer in a half is left out of that half.
constexpr std::size_t kMinPointsPerGroup = 3;

// The points of one half with their groups renumbered, and those groups' planes.
struct Half {
  std::vector<SolverPoint> points;
  std::vector<Eigen::Vector4d> planes;
};

Half MakeHalf(std::vector<SolverPoint> points, const std::vector<Eigen::Vector4d>& planes) {
  std::vector<std::size_t> count(planes.size(), 0);
  for (const SolverPoint& p : points) ++count.at(static_cast<std::size_t>(p.group));
  std::vector<int> renumbered(planes.size(), -1);
  Half half;
  for (std::size_t g = 0; g < planes.size(); ++g) {
    if (count[g] < kMinPointsPerGroup) continue;
    renumbered[g] = static_cast<int>(half.planes.size());
    half.planes.push_back(planes[g]);
  }
  for (SolverPoint& p : points) {
    const int g = renumbered[static_cast<std::size_t>(p.group)];
    if (g < 0) continue;
    p.group = g;
    half.points.push_back(p);
  }
  return half;
}

// The seven values of a solve: roll .. z, then the time offset correction.
ParameterVector ValuesOf(const SolverResult& r) {
  ParameterVector v;
  for (int i = 0; i < 6; ++i) v(i) = r.estimate[i];
  v(kTimeOffsetIndex) = r.time_offset_s;
  return v;
}

}  // namespace

SplitTest RunSplitTest(const std::vector<SolverPoint>& points, const SolverResult& solve,
                       const SolverOptions& options) {
  SplitTest out;
  if (points.empty() || solve.planes.empty()) {
    out.message = "no solve to split";
    return out;
  }
  // Each line's (or turn's) median point time cuts it in two.
  std::map<int, std::vector<double>> times;
  for (const SolverPoint& p : points) times[p.line_id].push_back(p.time_s);
  std::map<int, double> cut;
  for (auto& [line, t] : times) {
    auto mid = t.begin() + static_cast<std::ptrdiff_t>(t.size() / 2);
    std::nth_element(t.begin(), mid, t.end());
    cut[line] = *mid;
  }
  std::vector<SolverPoint> first, second;
  for (const SolverPoint& p : points) (p.time_s < cut[p.line_id] ? first : second).push_back(p);
  std::vector<SolverPoint>* parts[2] = {&first, &second};
  const char* names[2] = {"first", "second"};
  Half made[2];
  for (int k = 0; k < 2; ++k) {
    made[k] = MakeHalf(std::move(*parts[k]), solve.planes);
    if (made[k].points.empty()) {
      out.message = std::string("the ") + names[k] + " halves of the lines hold no plane";
      return out;
    }
  }
  // The two solves are independent: one per core, each on one thread (the same bits).
  SolverResult halves[2];
  std::string errors[2];
  SolverOptions half_options = options;
  half_options.num_threads = 1;
  ForEachInParallel(2, 0, [&](std::size_t k, std::size_t) {
    try {
      halves[k] = SolveExtrinsics(made[k].points, made[k].planes, solve.estimate, half_options,
                                  nullptr, solve.time_offset_s);
    } catch (const Error& e) {
      errors[k] = e.what();
    }
  });
  for (int k = 0; k < 2; ++k) {
    const Half& half = made[k];
    if (!errors[k].empty()) {
      out.message = std::string("the ") + names[k] + " halves could not be solved: " + errors[k];
      return out;
    }
    if (!halves[k].usable) {
      out.message =
          std::string("the ") + names[k] + " halves gave no usable solve: " + halves[k].message;
      return out;
    }
    (k == 0 ? out.points_first : out.points_second) = half.points.size();
  }
  out.computed = true;
  out.first_half = ValuesOf(halves[0]);
  out.second_half = ValuesOf(halves[1]);
  const auto sigma_a = halves[0].Sigma(), sigma_b = halves[1].Sigma();
  for (int i = 0; i < kSolverParameterCount; ++i) {
    out.sigma_first(i) = sigma_a[static_cast<std::size_t>(i)];
    out.sigma_second(i) = sigma_b[static_cast<std::size_t>(i)];
    out.difference(i) = out.first_half(i) - out.second_half(i);
    const bool held = i < 6 ? options.fixed[static_cast<std::size_t>(i)]
                            : !(halves[0].time_offset_estimated && halves[1].time_offset_estimated);
    const bool determined = halves[0].observability.parameters[i].determined &&
                            halves[1].observability.parameters[i].determined;
    const double sigma = std::hypot(out.sigma_first(i), out.sigma_second(i));
    if (held || !determined || !(sigma > 0) || !std::isfinite(sigma)) continue;
    out.ratio(i) = std::abs(out.difference(i)) / sigma;
    if (!(out.ratio(i) <= out.worst_ratio)) {
      out.worst_ratio = out.ratio(i);
      out.worst_parameter = i;
    }
  }
  return out;
}

std::string SplitTest::Summary() const {
  std::ostringstream s;
  if (!computed) {
    s << "repeatability (split test) not computed: " << message << ".";
    return s.str();
  }
  s << "repeatability (each line's halves solved apart, " << points_first << " + " << points_second
    << " points): ";
  if (worst_parameter < 0) {
    s << "no parameter to compare.";
    return s.str();
  }
  const bool angle = worst_parameter < 3, time = worst_parameter == kTimeOffsetIndex;
  s.setf(std::ios::fixed);
  s.precision(angle ? 4 : time ? 2 : 1);
  s << "largest difference " << SolverParameterName(worst_parameter) << " "
    << std::abs(difference(worst_parameter)) * (angle ? 1.0 : 1000.0)
    << (angle  ? " deg"
        : time ? " ms"
               : " mm");
  s.precision(1);
  s << " = " << worst_ratio << " sigma";
  if (Agrees()) {
    s << " (within " << kAgreementLimit << " sigma: the flight repeats itself).";
  } else {
    s << ". WARNING: above " << kAgreementLimit
      << " sigma, the two halves disagree: look for a trajectory jump, a moving object or a "
         "wrong plane association in one half, or fly the lines again.";
  }
  return s.str();
}

}  // namespace boresight

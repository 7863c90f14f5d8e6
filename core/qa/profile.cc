#include "core/qa/profile.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "core/qa/posed_line.h"
#include "core/util/error.h"

namespace boresight {

namespace {

double Median(std::vector<float>* values) {
  const std::size_t n = values->size();
  std::nth_element(values->begin(), values->begin() + n / 2, values->end());
  const double upper = (*values)[n / 2];
  if (n % 2 == 1) return upper;
  const double lower = *std::max_element(values->begin(), values->begin() + n / 2);
  return 0.5 * (lower + upper);
}

double MedianOf(std::vector<double> values) {
  const std::size_t n = values.size();
  std::sort(values.begin(), values.end());
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace

bool ProfileSection::Valid() const {
  return a_m.allFinite() && b_m.allFinite() && LengthM() >= 0.01 && width_m > 0.0 &&
         width_m <= 1000.0;
}

void ProfileOptions::Check() const {
  if (!(bin_m >= 0.01 && bin_m <= 1000.0))
    throw Error("profile option bin_m must be 0.01 to 1000 m");
  if (min_points_per_bin < 1) throw Error("profile option min_points_per_bin must be at least 1");
}

bool InSlice(const ProfileSection& section, const Eigen::Vector2d& p, double* along_m,
             double* across_m) {
  const double length = section.LengthM();
  if (!(length > 0.0)) return false;
  const Eigen::Vector2d u = (section.b_m - section.a_m) / length;
  const Eigen::Vector2d n(-u.y(), u.x());
  const Eigen::Vector2d d = p - section.a_m;
  const double along = d.dot(u);
  const double across = d.dot(n);
  if (along_m != nullptr) *along_m = along;
  if (across_m != nullptr) *across_m = across;
  return along >= 0.0 && along <= length && std::abs(across) <= 0.5 * section.width_m;
}

Profile ExtractProfile(const std::vector<LineCloud>& clouds, const Rigid3d& body_from_lidar,
                       const ProfileSection& section, const ProfileOptions& options,
                       ProgressSink* progress, double time_offset_correction_s) {
  options.Check();
  if (!section.Valid()) {
    throw Error(
        "the profile's section needs two distinct finite points and a width of 0 to "
        "1000 m");
  }
  Profile profile;
  profile.section = section;
  const double length = section.LengthM();
  // At most kMaxBins bins (a section across a whole flight gets wider ones).
  constexpr double kMaxBins = 100000.0;
  const double bin_m = std::max(options.bin_m, length / kMaxBins);
  const int bin_count = std::max(1, static_cast<int>(std::ceil(length / bin_m)));
  // Per line id: per bin, the heights of its points.
  std::map<int, std::vector<std::vector<float>>> heights;
  std::vector<ProfilePoint> all;
  const Eigen::Matrix3d r = body_from_lidar.rotation;
  const Eigen::Vector3d t = body_from_lidar.translation;
  std::size_t total = 0, done = 0;
  for (const LineCloud& c : clouds) total += c.points.size();
  LineCloud scratch;
  for (const LineCloud& posed_cloud : clouds) {
    const LineCloud& cloud = qa_internal::PosedAt(posed_cloud, time_offset_correction_s, &scratch);
    std::vector<std::vector<float>>* line_bins = nullptr;
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
      if ((i & 0xFFFF) == 0 && progress != nullptr) {
        if (progress->IsCancelRequested()) throw Cancelled();
        progress->Update("profile", total ? double(done + i) / double(total) : 0.0);
      }
      const PosedPoint& p = cloud.points[i];
      const Eigen::Vector3d q = p.local_from_body_rotation.toRotationMatrix() *
                                    (r * p.point_in_lidar_m.cast<double>() + t) +
                                p.local_from_body_translation_m.vector();
      double along = 0.0, across = 0.0;
      if (!q.allFinite() || !InSlice(section, q.head<2>(), &along, &across)) continue;
      all.push_back({static_cast<float>(along), static_cast<float>(across),
                     static_cast<float>(q.z()), cloud.line.id});
      if (line_bins == nullptr) {
        line_bins = &heights[cloud.line.id];
        if (line_bins->empty()) line_bins->resize(static_cast<std::size_t>(bin_count));
      }
      const int bin = std::min(bin_count - 1, static_cast<int>(along / bin_m));
      (*line_bins)[static_cast<std::size_t>(bin)].push_back(static_cast<float>(q.z()));
    }
    done += cloud.points.size();
  }
  profile.points_in_slice = all.size();
  if (options.max_points > 0 && all.size() > options.max_points) {
    const std::size_t stride = (all.size() + options.max_points - 1) / options.max_points;
    for (std::size_t i = 0; i < all.size(); i += stride) profile.points.push_back(all[i]);
  } else {
    profile.points = std::move(all);
  }
  for (const auto& entry : heights) profile.line_ids.push_back(entry.first);

  // Per bin: the median of every line with enough points, then every pair of them.
  std::map<std::pair<int, int>, std::vector<double>> by_pair;
  for (int bin = 0; bin < bin_count; ++bin) {
    std::vector<std::pair<int, double>> medians;  // (line id, median height)
    for (auto& [line_id, bins] : heights) {
      std::vector<float>& values = bins[static_cast<std::size_t>(bin)];
      if (values.size() < static_cast<std::size_t>(options.min_points_per_bin)) continue;
      medians.emplace_back(line_id, Median(&values));
    }
    const double centre = std::min(length, (bin + 0.5) * bin_m);
    for (std::size_t i = 0; i < medians.size(); ++i) {
      for (std::size_t j = i + 1; j < medians.size(); ++j) {
        const double dz = medians[j].second - medians[i].second;
        profile.bins.push_back({centre, medians[i].first, medians[j].first, dz});
        by_pair[{medians[i].first, medians[j].first}].push_back(dz);
      }
    }
  }
  for (auto& [key, values] : by_pair) {
    ProfileLinePair pair;
    pair.line_a = key.first;
    pair.line_b = key.second;
    pair.bins = values.size();
    pair.median_dz_m = MedianOf(values);
    profile.pairs.push_back(pair);
  }
  if (progress != nullptr) progress->Update("profile", 1.0);
  return profile;
}

}  // namespace boresight

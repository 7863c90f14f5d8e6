// PipelineOptions: Check() and the key/value table behind --set, YAML and the GUI.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

#include "core/pipeline/pipeline.h"
#include "core/pipeline/pipeline_internal.h"
#include "core/util/error.h"

namespace boresight {
namespace {

struct Field {
  std::string key;
  std::function<std::string(const PipelineOptions&)> get;
  std::function<void(PipelineOptions&, const std::string&)> set;
};

std::string FormatDouble(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

double ParseDouble(const std::string& key, const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw Error("option " + key + ": '" + text + "' is not a number");
}

long long ParseInt(const std::string& key, const std::string& text) {
  try {
    std::size_t used = 0;
    const long long v = std::stoll(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  throw Error("option " + key + ": '" + text + "' is not an integer");
}

bool ParseBool(const std::string& key, const std::string& text) {
  if (text == "true" || text == "1" || text == "yes" || text == "on") return true;
  if (text == "false" || text == "0" || text == "no" || text == "off") return false;
  throw Error("option " + key + ": '" + text + "' is not true/false");
}

template <typename T>
Field DoubleField(const std::string& key, T PipelineOptions::*section, double T::*member) {
  return {
      key, [=](const PipelineOptions& o) { return FormatDouble(o.*section.*member); },
      [=](PipelineOptions& o, const std::string& v) { o.*section.*member = ParseDouble(key, v); }};
}
template <typename T>
Field BoolField(const std::string& key, T PipelineOptions::*section, bool T::*member) {
  return {
      key,
      [=](const PipelineOptions& o) { return std::string(o.*section.*member ? "true" : "false"); },
      [=](PipelineOptions& o, const std::string& v) { o.*section.*member = ParseBool(key, v); }};
}
// A top-level flag of PipelineOptions.
Field BoolField(const std::string& key, bool PipelineOptions::*member) {
  return {key, [=](const PipelineOptions& o) { return std::string(o.*member ? "true" : "false"); },
          [=](PipelineOptions& o, const std::string& v) { o.*member = ParseBool(key, v); }};
}

// "<base>.enabled", "<base>.value_<unit>", "<base>.sigma_<unit>" of the prior `prior_of`
// picks (a generic lambda, called on const and non-const options).
template <typename PriorOf>
void AddPriorFields(const std::string& base, const std::string& unit, PriorOf prior_of,
                    std::vector<Field>* f) {
  const PriorOf& get = prior_of;
  const std::string enabled = base + ".enabled", value = base + ".value_" + unit,
                    sigma = base + ".sigma_" + unit;
  f->push_back(
      {enabled,
       [get](const PipelineOptions& o) { return std::string(get(o).enabled ? "true" : "false"); },
       [prior_of, enabled](PipelineOptions& o, const std::string& v) {
         prior_of(o).enabled = ParseBool(enabled, v);
       }});
  f->push_back({value, [get](const PipelineOptions& o) { return FormatDouble(get(o).value_m); },
                [prior_of, value](PipelineOptions& o, const std::string& v) {
                  prior_of(o).value_m = ParseDouble(value, v);
                }});
  f->push_back({sigma, [get](const PipelineOptions& o) { return FormatDouble(get(o).sigma_m); },
                [prior_of, sigma](PipelineOptions& o, const std::string& v) {
                  prior_of(o).sigma_m = ParseDouble(sigma, v);
                }});
}

template <typename T, typename I>
Field IntField(const std::string& key, T PipelineOptions::*section, I T::*member) {
  return {key, [=](const PipelineOptions& o) { return std::to_string(o.*section.*member); },
          [=](PipelineOptions& o, const std::string& v) {
            const long long x = ParseInt(key, v);
            if (x < 0 && std::is_unsigned<I>::value) throw Error("option " + key + " must be >= 0");
            o.*section.*member = static_cast<I>(x);
          }};
}

const std::vector<Field>& Fields() {
  static const std::vector<Field> fields = [] {
    using P = PipelineOptions;
    std::vector<Field> f;
    f.push_back(DoubleField("segmentation.max_heading_deviation_deg", &P::segmentation,
                            &SegmentationOptions::max_heading_deviation_deg));
    f.push_back(DoubleField("segmentation.max_heading_rate_degps", &P::segmentation,
                            &SegmentationOptions::max_heading_rate_degps));
    f.push_back(DoubleField("segmentation.max_height_deviation_m", &P::segmentation,
                            &SegmentationOptions::max_height_deviation_m));
    f.push_back(DoubleField("segmentation.max_vertical_rate_mps", &P::segmentation,
                            &SegmentationOptions::max_vertical_rate_mps));
    f.push_back(DoubleField("segmentation.min_speed_mps", &P::segmentation,
                            &SegmentationOptions::min_speed_mps));
    f.push_back(DoubleField("segmentation.min_duration_s", &P::segmentation,
                            &SegmentationOptions::min_duration_s));
    f.push_back(DoubleField("segmentation.rate_window_s", &P::segmentation,
                            &SegmentationOptions::rate_window_s));
    f.push_back(DoubleField("segmentation.trim_s", &P::segmentation, &SegmentationOptions::trim_s));
    f.push_back(
        DoubleField("line_cloud.voxel_size_m", &P::line_cloud, &LineCloudOptions::voxel_size_m));
    f.push_back(
        DoubleField("line_cloud.min_range_m", &P::line_cloud, &LineCloudOptions::min_range_m));
    f.push_back(
        DoubleField("line_cloud.max_range_m", &P::line_cloud, &LineCloudOptions::max_range_m));
    f.push_back(IntField("line_cloud.max_points", &P::line_cloud, &LineCloudOptions::max_points));
    f.push_back(IntField("line_cloud.threads", &P::line_cloud, &LineCloudOptions::threads));
    f.push_back({"planes.method", [](const P& o) { return std::string(ToString(o.planes.method)); },
                 [](P& o, const std::string& v) { o.planes.method = SacMethodFromString(v); }});
    f.push_back(DoubleField("planes.distance_threshold_m", &P::planes,
                            &PlaneDetectionOptions::distance_threshold_m));
    f.push_back(
        IntField("planes.max_iterations", &P::planes, &PlaneDetectionOptions::max_iterations));
    f.push_back(IntField("planes.min_points", &P::planes, &PlaneDetectionOptions::min_points));
    f.push_back(IntField("planes.max_planes", &P::planes, &PlaneDetectionOptions::max_planes));
    f.push_back(
        DoubleField("planes.voxel_size_m", &P::planes, &PlaneDetectionOptions::voxel_size_m));
    f.push_back(DoubleField("planes.cluster_tolerance_m", &P::planes,
                            &PlaneDetectionOptions::cluster_tolerance_m));
    f.push_back(
        DoubleField("planes.min_extent_m", &P::planes, &PlaneDetectionOptions::min_extent_m));
    f.push_back(DoubleField("planes.max_rms_m", &P::planes, &PlaneDetectionOptions::max_rms_m));
    f.push_back(IntField("planes.seed", &P::planes, &PlaneDetectionOptions::seed));
    f.push_back(
        DoubleField("planes.stop_fraction", &P::planes, &PlaneDetectionOptions::stop_fraction));
    f.push_back(IntField("planes.max_failed_attempts", &P::planes,
                         &PlaneDetectionOptions::max_failed_attempts));
    f.push_back(DoubleField("planes.consensus_cell_m", &P::planes,
                            &PlaneDetectionOptions::consensus_cell_m));
    f.push_back(IntField("planes.threads", &P::planes, &PlaneDetectionOptions::threads));
    f.push_back(DoubleField("association.max_normal_angle_deg", &P::association,
                            &AssociationOptions::max_normal_angle_deg));
    f.push_back(DoubleField("association.max_distance_m", &P::association,
                            &AssociationOptions::max_distance_m));
    f.push_back(DoubleField("association.extent_margin_m", &P::association,
                            &AssociationOptions::extent_margin_m));
    f.push_back(IntField("association.min_lines_per_group", &P::association,
                         &AssociationOptions::min_lines_per_group));
    f.push_back(IntField("sampling.max_points_per_plane", &P::sampling,
                         &SamplingOptions::max_points_per_plane));
    f.push_back(IntField("sampling.first_round_max_points_per_plane", &P::sampling,
                         &SamplingOptions::first_round_max_points_per_plane));
    f.push_back(DoubleField("sampling.min_point_spacing_m", &P::sampling,
                            &SamplingOptions::min_point_spacing_m));
    f.push_back(BoolField("sampling.turn_points", &P::sampling, &SamplingOptions::turn_points));
    f.push_back(DoubleField("sampling.turn_max_duration_s", &P::sampling,
                            &SamplingOptions::turn_max_duration_s));
    f.push_back(DoubleField("sampling.turn_max_distance_m", &P::sampling,
                            &SamplingOptions::turn_max_distance_m));
    f.push_back({"solver.loss", [](const P& o) { return std::string(ToString(o.solver.loss)); },
                 [](P& o, const std::string& v) { o.solver.loss = RobustLossFromString(v); }});
    f.push_back(DoubleField("solver.loss_scale_m", &P::solver, &SolverOptions::loss_scale_m));
    for (int i = 0; i < 6; ++i) {
      const std::string key = std::string("solver.fixed.") + Extrinsics::ParameterName(i);
      f.push_back(
          {key, [i](const P& o) { return std::string(o.solver.fixed[i] ? "true" : "false"); },
           [i, key](P& o, const std::string& v) { o.solver.fixed[i] = ParseBool(key, v); }});
    }
    for (int i = 0; i < 3; ++i) {
      AddPriorFields(
          std::string("solver.prior.") + Extrinsics::ParameterName(3 + i),
          "m", [i](auto& o) -> auto& { return o.solver.lever_arm_prior[i]; }, &f);
    }
    f.push_back(
        BoolField("solver.fixed.time_offset_s", &P::solver, &SolverOptions::fix_time_offset));
    // The prior's value is a correction to the manifest's time.lidar_time_offset_s, s.
    AddPriorFields(
        "solver.prior.time_offset_s", "s",
        [](auto& o) -> auto& { return o.solver.time_offset_prior; }, &f);
    f.push_back(
        DoubleField("solver.time_offset_range_s", &P::solver, &SolverOptions::time_offset_range_s));
    f.push_back(DoubleField("solver.max_sigma_time_offset_s", &P::solver,
                            &SolverOptions::max_sigma_time_offset_s));
    f.push_back(BoolField("solver.trajectory_correction", &P::solver,
                          &SolverOptions::trajectory_correction));
    f.push_back(
        DoubleField("solver.trajectory_sigma_m", &P::solver, &SolverOptions::trajectory_sigma_m));
    f.push_back(DoubleField("solver.trajectory_correlation_time_s", &P::solver,
                            &SolverOptions::trajectory_correlation_time_s));
    f.push_back(DoubleField("solver.trajectory_knot_spacing_s", &P::solver,
                            &SolverOptions::trajectory_knot_spacing_s));
    f.push_back(
        BoolField("solver.attitude_correction", &P::solver, &SolverOptions::attitude_correction));
    f.push_back(BoolField("solver.attitude_correction_heading", &P::solver,
                          &SolverOptions::attitude_correction_heading));
    f.push_back(BoolField("solver.record_noise_weighting", &P::solver,
                          &SolverOptions::record_noise_weighting));
    f.push_back(IntField("solver.max_iterations", &P::solver, &SolverOptions::max_iterations));
    f.push_back(
        DoubleField("solver.function_tolerance", &P::solver, &SolverOptions::function_tolerance));
    f.push_back(
        DoubleField("solver.parameter_tolerance", &P::solver, &SolverOptions::parameter_tolerance));
    f.push_back(DoubleField("solver.extrinsics_step_tolerance_deg", &P::solver,
                            &SolverOptions::extrinsics_step_tolerance_deg));
    f.push_back(DoubleField("solver.extrinsics_step_tolerance_m", &P::solver,
                            &SolverOptions::extrinsics_step_tolerance_m));
    f.push_back(DoubleField("solver.extrinsics_step_tolerance_s", &P::solver,
                            &SolverOptions::extrinsics_step_tolerance_s));
    f.push_back(IntField("solver.num_threads", &P::solver, &SolverOptions::num_threads));
    f.push_back(
        DoubleField("solver.cluster_duration_s", &P::solver, &SolverOptions::cluster_duration_s));
    f.push_back(BoolField("solver.jackknife", &P::solver, &SolverOptions::jackknife));
    f.push_back(
        BoolField("solver.analytic_derivatives", &P::solver, &SolverOptions::analytic_derivatives));
    f.push_back(IntField("solver.points_per_residual_block", &P::solver,
                         &SolverOptions::points_per_residual_block));
    f.push_back(BoolField("solver.compress_residual_blocks", &P::solver,
                          &SolverOptions::compress_residual_blocks));
    f.push_back(
        IntField("solver.jackknife_min_blocks", &P::solver, &SolverOptions::jackknife_min_blocks));
    f.push_back(BoolField("solver.jackknife_lines", &P::solver, &SolverOptions::jackknife_lines));
    f.push_back(
        IntField("solver.jackknife_min_lines", &P::solver, &SolverOptions::jackknife_min_lines));
    f.push_back(
        DoubleField("solver.max_sigma_angle_deg", &P::solver, &SolverOptions::max_sigma_angle_deg));
    f.push_back(
        DoubleField("solver.max_sigma_lever_m", &P::solver, &SolverOptions::max_sigma_lever_m));
    f.push_back(DoubleField("solver.max_correlation", &P::solver, &SolverOptions::max_correlation));
    f.push_back(DoubleField("solver.point_sigma_m", &P::solver, &SolverOptions::point_sigma_m));
    f.push_back(DoubleField("solver.outlier_rejection_sigma", &P::solver,
                            &SolverOptions::outlier_rejection_sigma));
    f.push_back(DoubleField("solver.outlier_floor_m", &P::solver, &SolverOptions::outlier_floor_m));
    f.push_back(DoubleField("solver.stabilizing_sigma_deg", &P::solver,
                            &SolverOptions::stabilizing_sigma_deg));
    f.push_back(
        DoubleField("solver.stabilizing_sigma_m", &P::solver, &SolverOptions::stabilizing_sigma_m));
    f.push_back(DoubleField("solver.ins_sigma_roll_pitch_deg", &P::solver,
                            &SolverOptions::ins_sigma_roll_pitch_deg));
    f.push_back(DoubleField("solver.ins_sigma_heading_deg", &P::solver,
                            &SolverOptions::ins_sigma_heading_deg));
    f.push_back(BoolField("information_floor.enabled", &P::information_floor));
    f.push_back(DoubleField("information_floor.range_sigma_m", &P::floor_noise,
                            &FloorNoise::range_sigma_m));
    f.push_back(DoubleField("information_floor.ins_sigma_horizontal_m", &P::floor_noise,
                            &FloorNoise::ins_sigma_horizontal_m));
    f.push_back(DoubleField("information_floor.ins_sigma_vertical_m", &P::floor_noise,
                            &FloorNoise::ins_sigma_vertical_m));
    f.push_back(DoubleField("information_floor.ins_sigma_roll_pitch_deg", &P::floor_noise,
                            &FloorNoise::ins_sigma_roll_pitch_deg));
    f.push_back(DoubleField("information_floor.ins_sigma_heading_deg", &P::floor_noise,
                            &FloorNoise::ins_sigma_heading_deg));
    f.push_back(BoolField("split_test", &P::split_test));
    f.push_back({"max_outer_iterations",
                 [](const P& o) { return std::to_string(o.max_outer_iterations); },
                 [](P& o, const std::string& v) {
                   o.max_outer_iterations = static_cast<int>(ParseInt("max_outer_iterations", v));
                 }});
    f.push_back({"outer_tolerance_deg",
                 [](const P& o) { return FormatDouble(o.outer_tolerance_deg); },
                 [](P& o, const std::string& v) {
                   o.outer_tolerance_deg = ParseDouble("outer_tolerance_deg", v);
                 }});
    f.push_back({"outer_tolerance_m", [](const P& o) { return FormatDouble(o.outer_tolerance_m); },
                 [](P& o, const std::string& v) {
                   o.outer_tolerance_m = ParseDouble("outer_tolerance_m", v);
                 }});
    f.push_back({"outer_tolerance_sigma",
                 [](const P& o) { return FormatDouble(o.outer_tolerance_sigma); },
                 [](P& o, const std::string& v) {
                   o.outer_tolerance_sigma = ParseDouble("outer_tolerance_sigma", v);
                 }});
    f.push_back({"initial_association_factor",
                 [](const P& o) { return FormatDouble(o.initial_association_factor); },
                 [](P& o, const std::string& v) {
                   o.initial_association_factor = ParseDouble("initial_association_factor", v);
                 }});
    f.push_back({"initial_detection_factor",
                 [](const P& o) { return FormatDouble(o.initial_detection_factor); },
                 [](P& o, const std::string& v) {
                   o.initial_detection_factor = ParseDouble("initial_detection_factor", v);
                 }});
    f.push_back({"refit_max_rms_growth_m",
                 [](const P& o) { return FormatDouble(o.refit_max_rms_growth_m); },
                 [](P& o, const std::string& v) {
                   o.refit_max_rms_growth_m = ParseDouble("refit_max_rms_growth_m", v);
                 }});
    f.push_back({"beam_groups", [](const P& o) { return std::to_string(o.beam_groups); },
                 [](P& o, const std::string& v) {
                   o.beam_groups = static_cast<int>(ParseInt("beam_groups", v));
                 }});
    f.push_back({"beam_group_rounds",
                 [](const P& o) { return std::to_string(o.beam_group_rounds); },
                 [](P& o, const std::string& v) {
                   o.beam_group_rounds = static_cast<int>(ParseInt("beam_group_rounds", v));
                 }});
    f.push_back(BoolField("split_groups_count_flight_lines", &P::split_groups_count_flight_lines));
    f.push_back(BoolField("trajectory_prior_from_manifest", &P::trajectory_prior_from_manifest));
    return f;
  }();
  return fields;
}

const Field& FindField(const std::string& key) {
  for (const Field& f : Fields()) {
    if (f.key == key) return f;
  }
  throw Error("unknown option '" + key + "' (see `boresight options`)");
}

}  // namespace

void SamplingOptions::Check() const {
  Require(max_points_per_plane >= 0 && first_round_max_points_per_plane >= 0,
          "sampling.max_points_per_plane and sampling.first_round_max_points_per_plane must be "
          ">= 0");
  Require(min_point_spacing_m >= 0, "sampling.min_point_spacing_m must be >= 0");
  Require(turn_max_duration_s >= 0 && turn_max_distance_m >= 0,
          "sampling.turn_max_duration_s and sampling.turn_max_distance_m must be >= 0");
}

void PipelineOptions::Check() const {
  segmentation.Check();
  line_cloud.Check();
  planes.Check();
  association.Check();
  sampling.Check();
  solver.Check();
  floor_noise.Check();
  Require(max_outer_iterations >= 1, "max_outer_iterations must be >= 1");
  Require(outer_tolerance_deg > 0, "outer_tolerance_deg must be > 0");
  Require(outer_tolerance_m > 0, "outer_tolerance_m must be > 0");
  Require(outer_tolerance_sigma >= 0 && std::isfinite(outer_tolerance_sigma),
          "outer_tolerance_sigma must be >= 0");
  Require(initial_association_factor >= 1, "initial_association_factor must be >= 1");
  Require(initial_detection_factor >= 1, "initial_detection_factor must be >= 1");
  Require(refit_max_rms_growth_m >= 0 && std::isfinite(refit_max_rms_growth_m),
          "refit_max_rms_growth_m must be >= 0 (0 = detect every round)");
  Require(beam_groups >= 1 && beam_groups <= 16, "beam_groups must be in 1..16");
  Require(beam_group_rounds >= 0, "beam_group_rounds must be >= 0");
  // NaN passes no comparison but infinity passes many: every number must be finite.
  for (const Field& f : Fields()) {
    const std::string text = f.get(*this);
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (end != text.c_str() && *end == '\0' && !std::isfinite(value)) {
      throw Error("option " + f.key + " must be finite, got " + text);
    }
  }
}

std::vector<std::string> PipelineOptionKeys() {
  std::vector<std::string> keys;
  for (const Field& f : Fields()) keys.push_back(f.key);
  return keys;
}

void SetPipelineOption(PipelineOptions* options, const std::string& key, const std::string& value) {
  FindField(key).set(*options, value);
}

std::string GetPipelineOption(const PipelineOptions& options, const std::string& key) {
  return FindField(key).get(options);
}

void SetPipelineOverrides(PipelineOptions* options,
                          const std::vector<std::pair<std::string, std::string>>& key_values) {
  bool prior_asked = false, prior_key_given = false;
  for (const auto& [key, value] : key_values) {
    SetPipelineOption(options, key, value);
    prior_asked = prior_asked || key == "solver.trajectory_sigma_m" ||
                  key == "solver.trajectory_correlation_time_s";
    prior_key_given = prior_key_given || key == "trajectory_prior_from_manifest";
  }
  if (prior_asked && !prior_key_given) options->trajectory_prior_from_manifest = false;
}

namespace {

// A key's path in the YAML mapping, in the order keys come (as YAML::Node keeps them).
struct YamlTree {
  std::string name;
  std::string key;  // leaves: the option key
  std::vector<YamlTree> children;

  void Add(const std::vector<std::string>& parts, std::size_t i, const std::string& full_key) {
    YamlTree* child = nullptr;
    for (YamlTree& c : children) {
      if (c.name == parts[i]) child = &c;
    }
    if (child == nullptr) {
      children.push_back({parts[i], "", {}});
      child = &children.back();
    }
    if (i + 1 == parts.size()) {
      child->key = full_key;
    } else {
      child->Add(parts, i + 1, full_key);
    }
  }
};

std::vector<std::string> KeyParts(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  return parts;
}

// "# "-comment lines at `indent`, words wrapped within 100 columns.
void WriteComment(const std::string& text, const std::string& indent, std::ostream& out) {
  std::istringstream words(text);
  std::string word, line;
  while (words >> word) {
    if (!line.empty() && indent.size() + 2 + line.size() + 1 + word.size() > 100) {
      out << indent << "# " << line << "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty()) out << indent << "# " << line << "\n";
}

void WriteCommented(const YamlTree& node, const PipelineOptions& options,
                    const std::map<std::string, PipelineOptionDoc>& docs, const std::string& indent,
                    std::ostream& out) {
  for (const YamlTree& c : node.children) {
    if (c.children.empty()) {
      const PipelineOptionDoc& doc = docs.at(c.key);
      WriteComment(doc.description, indent, out);
      out << indent << "# unit: " << doc.unit << ", default: " << doc.default_value << "\n";
      YAML::Emitter value;
      value << detail::ShortestNumberText(FindField(c.key).get(options));
      out << indent << c.name << ": " << value.c_str() << "\n";
    } else {
      out << indent << c.name << ":\n";
      WriteCommented(c, options, docs, indent + "  ", out);
    }
  }
}

}  // namespace

std::string PipelineOptionsToYaml(const PipelineOptions& options, bool with_descriptions) {
  if (with_descriptions) {
    YamlTree root;
    for (const Field& f : Fields()) root.Add(KeyParts(f.key), 0, f.key);
    std::map<std::string, PipelineOptionDoc> docs;
    for (PipelineOptionDoc& d : PipelineOptionDocs()) docs[d.key] = std::move(d);
    std::ostringstream out;
    WriteCommented(root, options, docs, "", out);
    return out.str();
  }
  YAML::Node root(YAML::NodeType::Map);
  for (const Field& f : Fields()) {
    std::vector<std::string> parts;
    std::stringstream ss(f.key);
    std::string part;
    while (std::getline(ss, part, '.')) parts.push_back(part);
    YAML::Node node = root;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      YAML::Node child = node[parts[i]];
      node.reset(child);
    }
    node[parts.back()] = f.get(options);
  }
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

PipelineOptions PipelineOptionsFromYaml(const std::string& yaml_text, const std::string& source) {
  PipelineOptions options;
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw Error(source + ": not valid YAML: " + e.what());
  }
  if (!root || root.IsNull()) return options;
  std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& node,
                                                                        const std::string& prefix) {
    if (!node.IsMap()) throw Error(source + ": '" + prefix + "' must be a mapping");
    for (const auto& kv : node) {
      const std::string key =
          prefix.empty() ? kv.first.as<std::string>() : prefix + "." + kv.first.as<std::string>();
      if (kv.second.IsMap()) {
        walk(kv.second, key);
      } else if (kv.second.IsScalar()) {
        try {
          SetPipelineOption(&options, key, kv.second.as<std::string>());
        } catch (const Error& e) {
          throw Error(source + ": " + e.what());
        }
      } else {
        throw Error(source + ": option '" + key + "' must be a scalar");
      }
    }
  };
  try {
    walk(root, "");
  } catch (const YAML::Exception& e) {  // e.g. a key that is itself a map or a list
    throw Error(source + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return options;
}

}  // namespace boresight

#include "perennial/evaluation/relations.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>

#include "perennial/core/error.hpp"
#include "perennial/evaluation/text_rows.hpp"
#include "perennial/io/regular_file.hpp"

namespace perennial::evaluation {

std::vector<Relation> read_relations(std::istream& in, std::string_view source) {
  std::vector<Relation> relations;
  read_numeric_rows(in, source, 8, [&](std::span<const double> v, std::size_t) {
    relations.push_back({v[0], v[1], {v[2], v[3], normalize_angle(v[7])}});
  });
  return relations;
}

std::vector<Relation> read_relations_file(const std::filesystem::path& path) {
  io::require_regular_file(path, "relations file");
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open", path.string()));
  return read_relations(in, path.string());
}

namespace {

struct LookedUp {
  Pose2 pose;
  bool interpolated;
};

std::optional<LookedUp> look_up(const filter::Trajectory& trajectory, double t,
                                const RelationOptions& options) {
  if (const auto i = trajectory.find(t, options.match_tolerance_s))
    return LookedUp{trajectory[*i].pose, false};
  if (!options.interpolate) return std::nullopt;
  const auto b = trajectory.bracket(t);
  if (!b || trajectory[b->upper].stamp - trajectory[b->lower].stamp > options.max_interpolation_gap_s)
    return std::nullopt;
  return LookedUp{interpolate(trajectory[b->lower].pose, trajectory[b->upper].pose, b->u), true};
}

}  // namespace

RelationEvaluation evaluate_relations(const filter::Trajectory& estimate, std::span<const Relation> relations,
                                      const RelationOptions& options) {
  RelationEvaluation out;
  std::vector<double> translation, rotation;
  for (const Relation& r : relations) {
    const auto p1 = look_up(estimate, r.t1, options);
    const auto p2 = look_up(estimate, r.t2, options);
    if (!p1 || !p2) {
      ++out.unusable;
      continue;
    }
    out.interpolated_poses +=
        static_cast<std::size_t>(p1->interpolated) + static_cast<std::size_t>(p2->interpolated);
    const Pose2 delta = p1->pose.inverse().compose(p2->pose);
    const Pose2 error = r.motion.inverse().compose(delta);
    RelationError e{r.t1, r.t2, std::hypot(error.x, error.y), std::abs(error.yaw) * 180.0 / std::numbers::pi};
    translation.push_back(e.translation_m);
    rotation.push_back(e.rotation_deg);
    out.errors.push_back(e);
  }
  out.used = out.errors.size();
  out.translation_m = summarize(translation);
  out.rotation_deg = summarize(rotation);
  return out;
}

}  // namespace perennial::evaluation

#include "host/tasks/control/control_config.hpp"

#include <cmath>

#include <fmt/format.h>

#include "host/config/suggest.hpp"

namespace colearn::host::control {

using config::LocatedError;
using config::Node;

const char* to_string(LearningSignal signal) {
  return signal == LearningSignal::Commanded ? "commanded" : "measured";
}

const char* to_string(TrackMode mode) { return mode == TrackMode::Frozen ? "frozen" : "online"; }

namespace {

/// Strict reader of one map section: every key must be among `known`, each read checks
/// type and range and reports at the value's FILE:LINE:COL.
class SectionReader {
 public:
  SectionReader(const Node* node, std::string section, const std::vector<std::string>& known)
      : node_(node), section_(std::move(section)) {
    if (node_ == nullptr || node_->is_null()) return;
    if (!node_->is_map())
      throw LocatedError(node_->where, fmt::format("{}: expected a map of settings", section_));
    for (std::size_t i = 0; i < node_->entries.size(); ++i) {
      const std::string& key = node_->entries[i].first;
      bool ok = false;
      for (const auto& k : known) ok = ok || k == key;
      if (!ok)
        throw LocatedError(i < node_->key_where.size() ? node_->key_where[i] : node_->where,
                           fmt::format("unknown key '{}.{}'{}; known keys: {}", section_, key,
                                       config::did_you_mean(key, known), config::join_names(known)));
    }
  }

  const Node* find(const std::string& key) const {
    if (node_ == nullptr || !node_->is_map()) return nullptr;
    const Node* value = node_->find(key);
    return (value && !value->is_null()) ? value : nullptr;
  }
  std::string name(const std::string& key) const { return section_ + "." + key; }

  /// A number; `lo`/`hi` bound it, `lo_open` makes the lower bound exclusive.
  double real(const std::string& key, double def, double lo, bool lo_open, double hi = INFINITY) const {
    const Node* v = find(key);
    if (!v) return def;
    if (!v->is_scalar()) throw LocatedError(v->where, fmt::format("{}: expected a number", name(key)));
    const double x = v->as_double();
    const bool low_ok = lo_open ? x > lo : x >= lo;
    if (!std::isfinite(x) || !low_ok || x > hi)
      throw LocatedError(v->where, fmt::format("{}: expected a number in {}{}, {}], got {}", name(key),
                                               lo_open ? "(" : "[", lo, hi, v->scalar));
    return x;
  }

  std::string choice(const std::string& key, const std::string& def, const std::vector<std::string>& allowed) const {
    const Node* v = find(key);
    if (!v) return def;
    if (!v->is_scalar()) throw LocatedError(v->where, fmt::format("{}: expected one of {}", name(key), config::join_names(allowed)));
    const std::string& text = v->as_string();
    for (const auto& a : allowed)
      if (a == text) return text;
    throw LocatedError(v->where, fmt::format("{}: expected one of {}, got '{}'{}", name(key), config::join_names(allowed),
                                             text, config::did_you_mean(text, allowed)));
  }

  std::string text(const std::string& key, const std::string& def) const {
    const Node* v = find(key);
    if (!v) return def;
    if (!v->is_scalar() || v->as_string().empty())
      throw LocatedError(v->where, fmt::format("{}: expected a non-empty string", name(key)));
    return v->as_string();
  }

  bool boolean(const std::string& key, bool def) const {
    const Node* v = find(key);
    if (!v) return def;
    if (!v->is_scalar()) throw LocatedError(v->where, fmt::format("{}: expected true or false", name(key)));
    return v->as_bool();
  }

  /// A list of exactly `size` numbers.
  std::optional<Eigen::VectorXd> vector(const std::string& key, Eigen::Index size) const {
    const Node* v = find(key);
    if (!v) return std::nullopt;
    if (!v->is_sequence() || static_cast<Eigen::Index>(v->items.size()) != size)
      throw LocatedError(v->where, fmt::format("{}: expected a list of {} numbers", name(key), size));
    Eigen::VectorXd out(size);
    for (Eigen::Index i = 0; i < size; ++i) {
      const Node& item = v->items[static_cast<std::size_t>(i)];
      if (!item.is_scalar()) throw LocatedError(item.where, fmt::format("{}[{}]: expected a number", name(key), i));
      out(i) = item.as_double();
      if (!std::isfinite(out(i)))
        throw LocatedError(item.where, fmt::format("{}[{}]: expected a finite number", name(key), i));
    }
    return out;
  }

  const Node& where_node() const { return *node_; }
  bool present() const { return node_ != nullptr && !node_->is_null(); }

 private:
  const Node* node_;
  std::string section_;
};

}  // namespace

ControlConfig parse_control(const Node& control, Eigen::Index joints) {
  if (!control.is_map())
    throw LocatedError(control.where, "control: expected a map with trajectory, collect, track (task: control needs it)");
  ControlConfig out;
  const SectionReader top(&control, "control",
                          {"trajectory", "feedback_gain", "damping", "collect", "track", "measures", "plots"});
  out.feedback_gain = top.real("feedback_gain", out.feedback_gain, 0.0, true);
  out.damping = top.real("damping", out.damping, 0.0, false);
  out.plots = top.boolean("plots", out.plots);

  const Node* trajectory_node = top.find("trajectory");
  if (!trajectory_node)
    throw LocatedError(control.where, "control.trajectory: missing; give the circle C1 (centre or centre_from_q, radius, period, plane)");
  const SectionReader trajectory(trajectory_node, "control.trajectory",
                                 {"centre", "centre_from_q", "ik_guess_q", "radius", "period", "plane"});
  TrajectoryConfig& t = out.trajectory;
  t.where = trajectory_node->where;
  if (auto c = trajectory.vector("centre", 3)) t.centre = Eigen::Vector3d((*c)(0), (*c)(1), (*c)(2));
  t.centre_from_q = trajectory.vector("centre_from_q", joints);
  t.ik_guess_q = trajectory.vector("ik_guess_q", joints);
  if (t.centre.has_value() == t.centre_from_q.has_value())
    throw LocatedError(t.where, "control.trajectory: give exactly one of centre (m) and centre_from_q (rad)");
  if (t.centre && !t.ik_guess_q)
    throw LocatedError(t.where, "control.trajectory: with centre, give ik_guess_q (joint angles near the circle's start)");
  t.radius = trajectory.real("radius", t.radius, 0.0, true);
  t.period = trajectory.real("period", t.period, 0.0, true);
  const std::string plane = trajectory.choice("plane", to_string(t.plane), {"xy", "yz", "xz"});
  circle_plane_from_string(plane, t.plane);

  const SectionReader collect(top.find("collect"), "control.collect",
                              {"duration", "perturbation", "perturbation_time_constant", "log", "test_fraction"});
  CollectConfig& c = out.collect;
  c.duration = collect.real("duration", c.duration, 0.0, true);
  c.perturbation = collect.real("perturbation", c.perturbation, 0.0, false);
  c.perturbation_time_constant = collect.real("perturbation_time_constant", c.perturbation_time_constant, 0.0, true);
  c.log = collect.text("log", c.log);
  if (c.log.find('/') != std::string::npos) {
    const Node* v = collect.find("log");
    throw LocatedError(v->where, "control.collect.log: expected a file name inside the run folder (no '/')");
  }
  c.test_fraction = collect.real("test_fraction", c.test_fraction, 0.0, false, 0.9);

  const SectionReader track(top.find("track"), "control.track", {"duration", "modes", "learning_signal"});
  TrackConfig& k = out.track;
  k.duration = track.real("duration", k.duration, 0.0, true);
  const std::string signal = track.choice("learning_signal", "commanded", {"commanded", "measured"});
  k.learning_signal = signal == "commanded" ? LearningSignal::Commanded : LearningSignal::Measured;
  if (const Node* modes = track.find("modes")) {
    const std::vector<std::string> allowed{"frozen", "online"};
    if (!modes->is_sequence() || modes->items.empty())
      throw LocatedError(modes->where, "control.track.modes: expected a non-empty list of frozen, online");
    k.modes.clear();
    for (const Node& item : modes->items) {
      const std::string name = item.is_scalar() ? item.as_string() : "";
      if (name != "frozen" && name != "online")
        throw LocatedError(item.where, fmt::format("control.track.modes: expected frozen or online, got '{}'{}", name,
                                                   config::did_you_mean(name, allowed)));
      const TrackMode mode = name == "frozen" ? TrackMode::Frozen : TrackMode::Online;
      for (TrackMode m : k.modes)
        if (m == mode) throw LocatedError(item.where, fmt::format("control.track.modes: '{}' is listed twice", name));
      k.modes.push_back(mode);
    }
  }

  const SectionReader measures(top.find("measures"), "control.measures", {"cutoff_hz", "skip"});
  MeasuresConfig& m = out.measures;
  m.skip = measures.real("skip", m.skip, 0.0, false);
  if (m.skip >= k.duration)
    throw LocatedError(measures.present() ? measures.where_node().where : control.where,
                       fmt::format("control.measures.skip: expected less than control.track.duration ({} s), got {} s",
                                   k.duration, m.skip));
  m.cutoff_hz = measures.real("cutoff_hz", m.cutoff_hz, 0.0, true);
  return out;
}

}  // namespace colearn::host::control

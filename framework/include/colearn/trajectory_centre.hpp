// colearn SDK: what trajectories placed around a centre in one plane of the base frame
// share (the in-tree circle and lissajous): the parameters `centre` (m) or
// `centre_from_q` (rad, resolved by the plant's forward kinematics), `ik_guess_q` and
// `plane`, checked the same way in every such plugin.
//
//     ParamSpecs specs = colearn::centred_trajectory_params();   // then the shape's own
//     CentredPlacement placement(params);                         // in the constructor
//     placement.setup(plant);                                     // in Trajectory::setup
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "colearn/error.hpp"
#include "colearn/params.hpp"
#include "colearn/plant.hpp"

namespace colearn {

/// centre, centre_from_q, ik_guess_q, plane.
inline ParamSpecs centred_trajectory_params() {
  return {
      ParamSpec::real_list("centre", {}, "centre in the base frame, 3 numbers; needs ik_guess_q ([] = use centre_from_q)")
          .with_unit("m"),
      ParamSpec::real_list("centre_from_q", {}, "active joint angles whose forward kinematics is the centre (exactly one "
                                                "of centre and centre_from_q)")
          .with_unit("rad"),
      ParamSpec::real_list("ik_guess_q", {}, "joint angles where the inverse kinematics for the start pose begins ([] = "
                                             "centre_from_q)")
          .with_unit("rad"),
      ParamSpec::string("plane", "xz", "plane of the path (base axes, in order: xz means u = x, v = z)")
          .one_of({"xy", "yz", "xz"}),
  };
}

/// The centre and plane of a centred trajectory, resolved against a plant.
class CentredPlacement {
 public:
  /// Checks the parameters of centred_trajectory_params() that do not need the plant.
  explicit CentredPlacement(const Params& params)
      : centre_given_(params.get_real_list("centre")),
        centre_from_q_(params.get_real_list("centre_from_q")),
        ik_guess_q_(params.get_real_list("ik_guess_q")) {
    if (centre_given_.empty() == centre_from_q_.empty())
      throw ConfigError(centre_given_.empty() ? "centre_from_q" : "centre",
                        "exactly one of centre (m) and centre_from_q (rad)");
    if (!centre_given_.empty() && centre_given_.size() != 3)
      throw ConfigError("centre", "a list of 3 numbers, got " + std::to_string(centre_given_.size()));
    if (!centre_given_.empty() && ik_guess_q_.empty())
      throw ConfigError("ik_guess_q", "joint angles near the path's start (needed with centre)");
    const std::string& plane = params.get_string("plane");
    u_ = plane == "yz" ? 1 : 0;
    v_ = plane == "xy" ? 1 : 2;
  }

  /// Sizes against the plant (task_dim 3, r joints) and the centre from FK if asked.
  void setup(const Plant& plant) {
    const PlantInfo info = plant.info();
    if (info.task_dim != 3)
      throw Error("a centred trajectory moves a 3-d position; the plant has task_dim " + std::to_string(info.task_dim));
    const auto r = static_cast<std::size_t>(info.joints);
    const auto check_size = [r](const char* name, const std::vector<double>& list) {
      if (!list.empty() && list.size() != r)
        throw ConfigError(name, "a list of " + std::to_string(r) + " numbers (one per active joint), got " +
                                    std::to_string(list.size()));
    };
    check_size("centre_from_q", centre_from_q_);
    check_size("ik_guess_q", ik_guess_q_);
    if (!centre_given_.empty()) {
      centre_ = Eigen::Vector3d(centre_given_[0], centre_given_[1], centre_given_[2]);
    } else {
      Eigen::VectorXd x(3);
      Eigen::MatrixXd jacobian(3, info.joints);
      plant.kinematics(Eigen::Map<const Eigen::VectorXd>(centre_from_q_.data(), info.joints), x, jacobian);
      centre_ = Eigen::Vector3d(x(0), x(1), x(2));
    }
    const std::vector<double>& guess = ik_guess_q_.empty() ? centre_from_q_ : ik_guess_q_;
    start_guess_ = Eigen::Map<const Eigen::VectorXd>(guess.data(), info.joints);
  }

  const Eigen::Vector3d& centre() const { return centre_; }
  /// Base axes spanning the plane, in order (xz: u = 0, v = 2).
  int u() const { return u_; }
  int v() const { return v_; }
  const char* plane() const { return u_ == 1 ? "yz" : v_ == 1 ? "xy" : "xz"; }
  const Eigen::VectorXd& start_guess() const { return start_guess_; }

 private:
  std::vector<double> centre_given_, centre_from_q_, ik_guess_q_;
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();
  Eigen::VectorXd start_guess_;
  int u_ = 0, v_ = 2;
};

}  // namespace colearn

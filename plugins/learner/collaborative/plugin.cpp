// Registers the collaborative learner as the learner plugin "collaborative".
#include "collaborative_learner.hpp"

#include "colearn/plugin.hpp"

namespace {
colearn::ParamSpecs collaborative_specs() { return colearn::collaborative::collaborative_param_specs(); }
}  // namespace

COLEARN_PLUGIN(colearn::Learner, colearn::collaborative::CollaborativeLearner, "collaborative", "1.0.0",
               "collaborative end-to-end learner: m sub-systems + collaborative layer, laws (14)-(16) with the "
               "analytic gain bound",
               collaborative_specs)

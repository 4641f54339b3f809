#include "cpmsim/plant/analytic_plant.hpp"

namespace cpmsim {

AnalyticPlant::AnalyticPlant(const Model& model, const FrictionParams& friction)
    : model_(model), friction_(friction) {
  validate(friction_);
  has_friction_ = friction_.any();
  lugre_ = has_friction_ && friction_.model == FrictionModel::lugre;
}

}  // namespace cpmsim

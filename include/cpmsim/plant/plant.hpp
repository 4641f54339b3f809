#pragma once
/// \file plant.hpp
/// The plant: the robot being simulated, as the closed loop (sim/simulation.hpp) sees it. The
/// loop observes the plant at the start of each step, gives it the force its actuators apply,
/// and asks it to advance one step; a plant whose integrator has stages inside a step (RK4) asks
/// the loop for the force at each stage (StageForce), which is how a controller runs
/// "continuously". Plants: AnalyticPlant (the Lagrangian model, RK4; plant/analytic_plant.hpp)
/// and MujocoPlant (MuJoCo's closed chain; plant/mujoco_plant.hpp). The controller's model is its
/// own (control/controller.hpp) and may differ from the plant's.
///
/// Every call here is made on the loop's hot path: implementations must not throw or allocate
/// after construction, and report what stops them as a PlantEvent.

#include <array>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/model/model.hpp"

namespace cpmsim {

/// Why a plant cannot go on.
enum class PlantEventCode {
  none,            ///< nothing happened
  non_finite,      ///< a NaN or inf in the state or the acceleration (or the engine gave up)
  singular,        ///< a limb came within the singularity margin of a singularity
  left_workspace,  ///< a limb could not reach the platform position
  interrupted,     ///< the loop's StageForce asked to stop (the loop knows why)
};

/// Size of PlantEvent::detail [chars], its terminating NUL included.
inline constexpr std::size_t kPlantDetailSize = 192;

/// Copies the NUL-terminated text into a detail buffer, truncated to fit (nullptr: empty).
/// Never allocates.
inline void set_detail(std::array<char, kPlantDetailSize>& detail, const char* text) {
  std::size_t n = 0;
  if (text != nullptr) {
    for (; n + 1 < detail.size() && text[n] != '\0'; ++n) detail[n] = text[n];
  }
  detail[n] = '\0';
}

struct PlantEvent {
  PlantEventCode code = PlantEventCode::none;
  double time = 0.0;  ///< [s]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< platform position then [m]
  int limb = -1;                ///< 0-based limb at fault, -1 if none
  double measure = 0.0;         ///< |sin(th_i1 - th_i2)| of that limb (singular)
  /// What the plant's engine said, NUL-terminated, or empty: e.g. "MuJoCo error: Stack
  /// overflow" (non_finite). A fixed buffer, so that an event never allocates.
  std::array<char, kPlantDetailSize> detail{};
};

/// The loop's side of a step whose integrator has stages: the force applied at an intermediate
/// state. plant_terms: the plant's dynamics terms at that state, when it has them (analytic
/// plant), else nullptr. Return false to stop the run (the loop records why).
class StageForce {
 public:
  virtual bool stage_force(double t, const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                           const DynamicsTerms* plant_terms, Eigen::Vector3d& force) = 0;

 protected:
  ~StageForce() = default;
};

/// The robot being simulated. A step of the loop at time t = k h:
///   observe(t)            evaluate the plant at its current state (false: event())
///   ... the loop reads position(), velocity(), angles(), terms(), runs the controller ...
///   apply(t, force)       the force from now on (false: the plant cannot take it)
///   advance(k, h, stages) integrate to (k + 1) h; with stages, the force at each stage comes
///                         from stages->stage_force, else the applied force is held.
class Plant {
 public:
  virtual ~Plant() = default;

  /// The analytic model this plant integrates, or nullptr. When it equals the controller's
  /// model, the loop passes terms() to the controller instead of letting it evaluate its model.
  virtual const Model* model() const { return nullptr; }
  /// Whether advance() evaluates forces within a step (true: RK4 stages) or holds the applied
  /// force over it (false: MuJoCo, whose controls are constant within a step).
  virtual bool evaluates_stages() const = 0;
  /// Stops at limbs closer than this to a singularity (|sin(th_i1 - th_i2)|).
  void set_singularity_margin(double margin) { singularity_margin_ = margin; }
  double singularity_margin() const { return singularity_margin_; }

  /// Places the plant at (q0, q0_dot) at t = 0. False if it cannot be placed there.
  virtual bool reset(const Eigen::Vector3d& q0, const Eigen::Vector3d& qd0) = 0;
  /// Evaluates the plant at its current state at time t [s]. False, with event() set, if the
  /// state is not finite, a limb is singular or outside the workspace.
  virtual bool observe(double t) = 0;
  /// The state observed last [m, m/s], the passive angles there [rad].
  virtual const Eigen::Vector3d& position() const = 0;
  virtual const Eigen::Vector3d& velocity() const = 0;
  virtual PassiveAngles angles() const = 0;
  /// The plant's dynamics terms at the observed state, when it has them (else nullptr).
  virtual const DynamicsTerms* terms() const { return nullptr; }
  /// The sliders' friction force at the observed state [N], opposing their motion (the force
  /// the actuators must overcome; dynamics/friction.hpp); zero for a plant without friction.
  virtual Eigen::Vector3d friction() const { return Eigen::Vector3d::Zero(); }
  /// The actuator force applied from the observed state on [N]. False, with event() set, if the
  /// plant cannot take it (a non-finite acceleration).
  virtual bool apply(double t, const Eigen::Vector3d& force) = 0;
  /// Integrates from t = k h to (k + 1) h [s]. False, with event() set, to stop.
  virtual bool advance(std::int64_t k, double h, StageForce* stages) = 0;

  /// What stopped the plant last (code none if nothing did).
  const PlantEvent& event() const { return event_; }

 protected:
  // Records an event and returns false (for `return fail(...)`); detail: the engine's message
  // (copied, truncated), or nullptr.
  bool fail(PlantEventCode code, double t, const Eigen::Vector3d& q, int limb = -1,
            double measure = 0.0, const char* detail = nullptr) {
    event_.code = code;
    event_.time = t;
    event_.position = q;
    event_.limb = limb;
    event_.measure = measure;
    set_detail(event_.detail, detail);
    return false;
  }
  void clear_event() { event_ = PlantEvent{}; }

 private:
  PlantEvent event_;
  double singularity_margin_ = 0.01;
};

}  // namespace cpmsim

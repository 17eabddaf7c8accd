// State predictors under acoustic delay (docs/model.md#the-predictor-slot):
// from the packets a hunter has received (collaborator states sent at earlier
// steps), estimate where a collaborator is now. This header holds the
// torch-free ones: `hold` (the stale state), `dead_reckoning` (constant speed
// and turn rate through the kinematics), `kalman` (an extended Kalman filter on
// a constant-turn-rate-and-velocity model, updated at each packet's send time
// and predicted to now) and `oracle` (the true state, the upper bound).
#ifndef AUVHUNT_LEARNER_PREDICTORS_H_
#define AUVHUNT_LEARNER_PREDICTORS_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "sim/vehicle.h"

namespace auvhunt::learner {

// One received packet: a collaborator's true state at the step it was sent.
struct Packet {
  int sent_step = 0;
  sim::VehicleState state;
};

// Predicts one collaborator's state; one instance per (env, observer, mate)
// or per (env, mate) with a uniform delay. Not thread-safe.
class StatePredictor {
 public:
  virtual ~StatePredictor() = default;
  virtual const char* name() const = 0;
  // Forgets everything (a new episode).
  virtual void Reset() = 0;
  // A packet arrived (packets arrive in send order).
  virtual void Receive(const Packet& packet) = 0;
  // The state estimated at step `now` (1 s steps), or the newest packet's
  // state when nothing can be said. `truth` is used only by `oracle`.
  virtual sim::VehicleState Predict(int now, const sim::VehicleState& truth) const = 0;
};

// hold | dead_reckoning | kalman | oracle. INVALID_ARGUMENT for other names.
absl::StatusOr<std::unique_ptr<StatePredictor>> MakePredictor(const std::string& name,
                                                              double dt = 1.0);
// The names MakePredictor accepts.
std::vector<std::string> PredictorNames();

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_PREDICTORS_H_

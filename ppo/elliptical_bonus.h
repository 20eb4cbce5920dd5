// The OPPO+ / E3B optimism bonus: features phi(s) (the value network's last hidden layer) -> b(s) =
// sqrt(phi^T Lambda^{-1} phi) -> Lambda += phi phi^T, with Lambda^{-1} kept by Sherman-Morrison rank-1 updates.
//
//   Lambda_0 = lambda * I;   A = Lambda^{-1};   u = A phi;   b = sqrt(phi . u);   A -= u u^T / (1 + phi . u)
//
// The bonus of a state is taken before the state itself enters Lambda, so a state seen for the first time gets the
// largest bonus and a state seen again gets less. One slot per scope: a single slot for the multi-batch scope
// (every env's states share one Lambda per update), one slot per env for the episode scope. Double precision keeps
// the inverse within 1e-4 of a direct inverse after 10^4 updates. The caller scales b by the annealed beta_u.
//
// Threading: one owner (the actor stepping the envs of its slots); slots are independent, so different threads may
// use disjoint slots.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "ppo/config.h"

namespace gridppo::ppo {

// Which Lambda a transition enters. The episode scope keeps one per env (reset at its episode starts), the
// multi-batch scope one for all envs; state-action features phi(s) (x) e_a make Lambda block-diagonal, one block per
// action, as the theory's phi(s, a) does for a one-hot action: an action seldom taken in a state keeps a large bonus.
struct BonusSlots {
  int envs = 1;     // envs with their own Lambda (episode scope), else 1
  int actions = 1;  // n_actions with state-action features, else 1

  int count() const { return envs * actions; }
  int Slot(int env, int action) const { return (envs > 1 ? env : 0) * actions + (actions > 1 ? action : 0); }
};

// The layout oppo.bonus_scope and oppo.bonus_features ask for, over n_envs envs.
inline BonusSlots BonusLayout(const OppoSection& oppo, int n_envs, int n_actions) {
  return {.envs = oppo.bonus_scope == BonusScope::kEpisode ? n_envs : 1,
          .actions = oppo.bonus_features == BonusFeatures::kStateAction ? n_actions : 1};
}

class EllipticalBonus {
 public:
  EllipticalBonus(int dim, double lambda, int slots);

  // b(phi) with the slot's current Lambda, then the rank-1 update. phi has dim() floats.
  double Observe(int slot, const float* phi);
  // Lambda = lambda * I again (a new multi-batch, or a new episode of that env).
  void Reset(int slot);
  // Observes phi into the slot of (env, action); resets that env's slots first at its episode start when each env
  // has its own.
  double Observe(const BonusSlots& layout, int env, int action, bool episode_start, const float* phi);
  void ResetAll();

  int dim() const { return dim_; }
  int slots() const { return static_cast<int>(inverse_.size()); }
  double lambda() const { return lambda_; }
  const Eigen::MatrixXd& inverse(int slot) const { return inverse_[slot]; }
  Eigen::MatrixXd& mutable_inverse(int slot) { return inverse_[slot]; }  // checkpoint import

 private:
  int dim_;
  double lambda_;
  std::vector<Eigen::MatrixXd> inverse_;
  Eigen::VectorXd phi_, u_, w_;  // scratch
};

}  // namespace gridppo::ppo

// Sherman-Morrison maintenance of Lambda^{-1} for the elliptical exploration bonus.
#include "ppo/elliptical_bonus.h"

#include <cassert>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace gridppo::ppo {

EllipticalBonus::EllipticalBonus(int dim, double lambda, int slots)
    : dim_(dim), lambda_(lambda), inverse_(slots), phi_(dim), u_(dim), w_(dim) {
  if (!(lambda > 0)) {
    std::ostringstream msg;
    msg << "oppo.bonus_lambda must be > 0 (got " << lambda << ")";
    throw std::invalid_argument(msg.str());
  }
  ResetAll();
}

void EllipticalBonus::Reset(int slot) { inverse_[slot] = Eigen::MatrixXd::Identity(dim_, dim_) / lambda_; }

void EllipticalBonus::ResetAll() {
  for (int s = 0; s < slots(); ++s) Reset(s);
}

double EllipticalBonus::Observe(int slot, const float* phi) {
  Eigen::MatrixXd& a = inverse_[slot];
  for (int i = 0; i < dim_; ++i) phi_[i] = phi[i];
  // Plain GEMV and one in-place rank-1 update of the whole matrix with a pre-scaled vector: 3.5x faster at dim 64
  // than Eigen's symmetric product followed by (u u^T) / c (elliptical_bonus_benchmark). A stays symmetric to
  // rounding; the test holds it to a direct inverse after 10^4 updates.
  u_.noalias() = a * phi_;
  const double q = phi_.dot(u_);
  w_ = u_ / (1.0 + q);
  a.noalias() -= w_ * u_.transpose();
  return std::sqrt(std::max(q, 0.0));
}

double EllipticalBonus::Observe(const BonusSlots& layout, int env, int action, bool episode_start, const float* phi) {
  assert(layout.count() == slots());
  if (layout.envs > 1 && episode_start) {
    for (int a = 0; a < layout.actions; ++a) Reset(layout.Slot(env, a));
  }
  return Observe(layout.Slot(env, action), phi);
}

}  // namespace gridppo::ppo

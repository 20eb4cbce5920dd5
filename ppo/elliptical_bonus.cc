// Sherman-Morrison maintenance of Lambda^{-1} for the elliptical exploration bonus.
#include "ppo/elliptical_bonus.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace gridppo::ppo {

EllipticalBonus::EllipticalBonus(int dim, double lambda, int slots)
    : dim_(dim), lambda_(lambda), inverse_(slots), phi_(dim), u_(dim) {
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
  // A is symmetric, so u = A phi also equals (phi^T A)^T; the update keeps it symmetric.
  u_.noalias() = a.selfadjointView<Eigen::Lower>() * phi_;
  const double q = phi_.dot(u_);
  a.noalias() -= (u_ * u_.transpose()) / (1.0 + q);
  return std::sqrt(std::max(q, 0.0));
}

}  // namespace gridppo::ppo

// S.1 (Section V): the softmax policy psi_theta(a|q) = exp(theta_{q,a}) / sum_b exp(theta_{q,b})
// satisfies Assumption 1: ||grad log pi|| and ||grad^2 log pi|| are bounded. Explicit bounds:
//   grad_{theta_q} log pi(a|q) = e_a - pi(.|q):  ||.||_2^2 = (1 - pi_a)^2 + sum_{b != a} pi_b^2 <= 2 (1 - pi_a)^2 <= 2;
//   grad^2_{theta_q} log pi(a|q) = -(diag(pi) - pi pi^T), positive semidefinite up to sign, so
//   ||.||_F <= trace = sum_b pi_b (1 - pi_b) <= 1.
// Checked as inequalities with MPFI, on softmax rows of random logits (uniform in [-s, s] for
// s = 1, 10, 100: near-deterministic rows included), sized like each case's policy rows.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include <random>

#include "expectations.hpp"

namespace apx::proofs {
namespace {
const RegisterIntervalClaim kS1(IntervalClaim{
    "S.1", "the softmax class satisfies Assumption 1: ||grad log pi||_2 <= sqrt 2, ||grad^2 log pi||_F <= 1",
    "||grad log psi_theta(a|q)|| and ||grad^2 log psi_theta(a|q)|| are bounded (here: by sqrt 2 and 1)",
    "left: certified norms of the softmax's derivatives at random logits (MPFI); right: the bounds",
    [](const CheckCase& c, const std::function<bool(IntervalComparison&&)>& emit) {
      if (c.horizon != 0) return;  // one draw of logits per model
      const MpfiPrecision precision(kClaimPrecisionBits);
      const int nA = c.model.n_actions();
      std::mt19937_64 rng(static_cast<std::uint64_t>(c.model.n_states() * 131 + nA * 17 + c.model.n_obs()));
      const Mpfi root2 = sqrt(Mpfi(2)), one = 1;
      for (int scale : {1, 10, 100})
        for (int draw = 0; draw < 4; ++draw) {
          std::uniform_int_distribution<int> u(-1000, 1000);
          std::vector<Mpfi> e(nA);
          Mpfi sum = 0;
          std::vector<Rational> theta(nA);
          for (int a = 0; a < nA; ++a) {
            theta[a] = Rational(u(rng) * scale, 1000);
            e[a] = exp(mpfi_of(theta[a]));
            sum += e[a];
          }
          std::vector<Mpfi> pi(nA);
          for (int a = 0; a < nA; ++a) pi[a] = e[a] / sum;
          Mpfi frob2 = 0;
          for (int a = 0; a < nA; ++a)
            for (int b = 0; b < nA; ++b) {
              Mpfi h = (a == b ? pi[a] : Mpfi(0)) - pi[a] * pi[b];
              frob2 += h * h;
            }
          for (int a = 0; a < nA; ++a) {
            Mpfi g2 = 0;
            for (int b = 0; b < nA; ++b) {
              Mpfi g = (a == b ? Mpfi(1) : Mpfi(0)) - pi[b];
              g2 += g * g;
            }
            nlohmann::json where = {{"scale", scale}, {"action", a}};
            for (int b = 0; b < nA; ++b) where["theta"].push_back(theta[b].str());
            where["norm"] = "grad";
            if (!emit(IntervalComparison{where, sqrt(g2), root2})) return;
          }
          nlohmann::json where = {{"scale", scale}, {"norm", "hessian"}};
          for (int b = 0; b < nA; ++b) where["theta"].push_back(theta[b].str());
          if (!emit(IntervalComparison{where, sqrt(frob2), one})) return;
        }
    },
    true}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

// T2.d (proof of Theorem 2, the Hessian display):
//   grad^2 H = E_y[ grad H(S0|Y=y) grad log P_theta(y)^T + H(S0|Y=y) grad^2 log P_theta(y) ]
//            = E_y[ H(S0|Y=y) grad^2 log P_theta(y) ].
// Left: apx's engine Hessian (exact arithmetic, certified). The two printed expectations are
// summed over every y in Y_theta: grad H(S0|Y=y) = -sum_s0 grad P(s0|y) (log P(s0|y) + 1) by the
// quotient rule on the path sums; grad^2 log P = W''/W - W'W'^T/W^2. Both equalities are
// compared, for every pair of logits, in nats.
// Scope: also checked on general POMDPs (P(s'|s, a)): the statement does not name the transition matrix.
#include "expectations.hpp"

namespace apx::proofs {
namespace {
const RegisterIntervalClaim kT2d(IntervalClaim{
    "T2.d", "grad^2 H = E_y[grad H(y) grad log P(y)^T + H(y) grad^2 log P(y)] = E_y[H(y) grad^2 log P(y)]",
    "grad^2 H(S0|Y; theta) = E_y [ grad H(S0|Y=y) grad log P_theta(y) + H(S0|Y=y) grad^2 log P_theta(y) ] "
    "= E_y [ H(S0|Y=y) grad^2 log P_theta(y) ]",
    "left: the engine's certified Hessian; right: both printed expectations over all y, MPFI",
    [](const CheckCase& c, const std::function<bool(IntervalComparison&&)>& emit) {
      EngineResult r = engine_result(c, true);
      auto terms = sequence_terms(c);
      const int D = c.policy.n_params();
      // grad H(S0 | Y = y) per sequence, on the sequence's parameters
      std::vector<std::vector<Mpfi>> grad_hy(terms.size());
      for (std::size_t s = 0; s < terms.size(); ++s) {
        const auto& t = terms[s];
        const std::size_t n = t.d.params.size();
        grad_hy[s].assign(n, Mpfi(0));
        for (std::size_t j = 0; j < t.posterior.size(); ++j) {
          const Rational& post = t.posterior[j];
          if (post == 0) continue;
          int s0 = c.model.initial_support[j];
          Mpfi f = mpfi_of(open_loop_by_paths(c.model, t.y, s0)), mu = mpfi_of(c.model.initial[s0]);
          for (std::size_t k = 0; k < n; ++k) {
            Mpfi djoint = mu * t.d.dw[k] * f, dpy = t.d.dw[k] * mpfi_of(t.fy), joint = mpfi_of(post) * t.py;
            Mpfi dpost = (djoint * t.py - joint * dpy) / (t.py * t.py);
            grad_hy[s][k] -= dpost * (log_enclosure(post, kClaimPrecisionBits) + 1);
          }
        }
      }
      for (int i = 0; i < D; ++i)
        for (int l = 0; l < D; ++l) {
          Mpfi first = 0, second = 0;
          for (std::size_t s = 0; s < terms.size(); ++s) {
            const auto& t = terms[s];
            int a = local_index(t.d, i), b = local_index(t.d, l);
            if (a < 0 || b < 0) continue;
            const std::size_t n = t.d.params.size();
            Mpfi glog_b = t.d.dw[b] / t.d.w;
            Mpfi hlog = t.d.d2w[a * n + b] / t.d.w - t.d.dw[a] * t.d.dw[b] / (t.d.w * t.d.w);
            Mpfi h_term = t.py * hlog * t.entropy;
            first += t.py * glog_b * grad_hy[s][a] + h_term;
            second += h_term;
          }
          nlohmann::json where = {{"row", param_json(c.model, c.policy, i)}, {"col", param_json(c.model, c.policy, l)}};
          Mpfi lhs = mpfi_of(r.hessian[static_cast<std::size_t>(i) * D + l]);
          where["equality"] = "first";
          if (!emit(IntervalComparison{where, lhs, first})) return;
          where["equality"] = "second";
          if (!emit(IntervalComparison{where, first, second})) return;
        }
    }}, ClaimScope::AlsoGeneral);
}  // namespace
}  // namespace apx::proofs

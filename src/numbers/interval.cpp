#include "apx/numbers/interval.hpp"


namespace apx {

Enclosure enclosure_of(const DInterval& x) { return enclosure_of_bounds(x.inf(), x.sup()); }

DInterval dinterval_of(const Rational& q) {
  mpfr_t t;
  mpfr_init2(t, 53);
  mpfr_set_q(t, q.backend().data(), MPFR_RNDD);
  double lo = mpfr_get_d(t, MPFR_RNDD);
  mpfr_set_q(t, q.backend().data(), MPFR_RNDU);
  double hi = mpfr_get_d(t, MPFR_RNDU);
  mpfr_clear(t);
  return DInterval(lo, hi);
}

DInterval dinterval_of(const Mpfi& x) {
  const mpfi_t& v = x.backend().data();
  return DInterval(mpfr_get_d(&v->left, MPFR_RNDD), mpfr_get_d(&v->right, MPFR_RNDU));
}

}  // namespace apx

"""Certified enclosures, as results carry them."""
from fractions import Fraction

from ._common import InputError


class Enclosure:
    """[lower, upper] around the true value: certified unless arithmetic == "double".
    The endpoints are exact Fractions of the printed decimals (rounded outward)."""

    __slots__ = ("lower", "upper", "arithmetic", "lower_text", "upper_text", "precision")

    def __init__(self, d, arithmetic, precision=None):
        self.lower_text, self.upper_text = d["lower"], d["upper"]
        self.lower, self.upper = Fraction(d["lower"]), Fraction(d["upper"])
        self.arithmetic = arithmetic
        self.precision = precision  # the run's working bits, when known

    def mpf(self, prec=None):
        """(lower, upper) as mpmath.mpf at `prec` bits (default: the run's precision), rounded
        outward, so the pair still encloses the true value. Needs mpmath (python3-mpmath)."""
        import mpmath
        from mpmath import libmp
        bits = int(prec or self.precision or 128)
        if bits < 2:
            raise InputError("prec must be at least 2 bits, not %d" % bits)
        down = libmp.from_rational(self.lower.numerator, self.lower.denominator, bits, libmp.round_floor)
        up = libmp.from_rational(self.upper.numerator, self.upper.denominator, bits, libmp.round_ceiling)
        return mpmath.mp.make_mpf(down), mpmath.mp.make_mpf(up)  # make_mpf: no second rounding

    certified = property(lambda self: self.arithmetic != "double")
    mid = property(lambda self: float((self.lower + self.upper) / 2))
    width = property(lambda self: self.upper - self.lower)

    def __contains__(self, x):
        q = x if isinstance(x, Fraction) else Fraction(x)
        return self.lower <= q <= self.upper

    def __float__(self):
        return self.mid

    def __repr__(self):
        return "Enclosure([%s, %s], %s)" % (self.lower_text, self.upper_text, self.arithmetic)


class EnclosureArray:
    """Enclosures indexed like the policy's logits: .lower, .upper, .mid as NumPy arrays (lower
    and upper as object arrays of Fractions), and [i] the Enclosure at a flat or (q, a) index."""

    def __init__(self, items, shape, arithmetic, precision=None):
        import numpy as np
        self.items = [Enclosure(d, arithmetic, precision) for d in items]
        self.shape = shape
        self.lower = np.array([e.lower for e in self.items], dtype=object).reshape(shape)
        self.upper = np.array([e.upper for e in self.items], dtype=object).reshape(shape)
        self.mid = np.array([e.mid for e in self.items], dtype=float).reshape(shape)

    def __len__(self):
        return len(self.items)

    def __getitem__(self, index):
        import numpy as np
        if isinstance(index, tuple):
            index = int(np.ravel_multi_index(index, self.shape))
        return self.items[index]

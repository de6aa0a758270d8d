"""Hypothesis strategies for hostile input, shared by the fuzz suite (tests/fuzz/).

Every public entry is fed "mostly valid" arguments (so that the deep code runs) mixed with
wild ones: NaN, infinities, signed zeros, subnormals, 1e±308, huge integers, booleans,
strings, ``None``, lists and complex numbers. The invariants checked by the tests:

* only ``ValueError`` or ``TypeError`` escape (warnings are errors under pytest);
* valid input gives finite output;
* input files are never modified (CLI tests).

Example counts: the ``dev`` and ``ci`` profiles run each test with its base budget; the
``nightly`` profile (``HYPOTHESIS_PROFILE=nightly``) with 20 times more.
"""

from __future__ import annotations

from typing import Any

from hypothesis import settings
from hypothesis import strategies as st

#: Tap limit passed to the designs under fuzz: realizations stay fast, and the limit
#: itself is exercised.
FUZZ_MAX_TAPS = 4001

EXPECTED = (ValueError, TypeError)

SPECIAL_FLOATS = (0.0, -0.0, 5e-324, 1e-308, 1e-300, 1e-12, 0.5, 1.0, 2.0, 999.9999, 1000.0,
                  1000.0001, 2.5e15, 1e16, 1e300, 1e308, -1.0, -0.5, -1e308, float("nan"),
                  float("inf"), float("-inf"))


def budget(base: int) -> int:
    """Examples for a test: ``base`` by default, 20 times more under the nightly profile."""
    current = settings().max_examples
    return base if current < 1000 else 20 * base


def wild_numbers() -> st.SearchStrategy[Any]:
    """Any float (NaN and infinities included), special values and huge integers."""
    return st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                     st.sampled_from(SPECIAL_FLOATS),
                     st.integers(-(2**80), 2**80),
                     st.sampled_from([10**12, -(10**12), 2**63, 10**400]))


def junk() -> st.SearchStrategy[Any]:
    """Values of the wrong type."""
    return st.one_of(st.none(), st.booleans(), st.text(max_size=4),
                     st.lists(st.floats(allow_nan=False), max_size=2),
                     st.complex_numbers(max_magnitude=10.0))


def mostly(valid: st.SearchStrategy[Any], *,
           wild: st.SearchStrategy[Any] | None = None) -> st.SearchStrategy[Any]:
    """``valid`` 80 % of the time, otherwise a wild number or junk."""
    bad = wild if wild is not None else st.one_of(wild_numbers(), junk())
    return st.integers(0, 9).flatmap(lambda i: valid if i < 8 else bad)

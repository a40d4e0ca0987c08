"""How numbers read on the screens: zero as zero, relative to the numbers a value came from."""

from __future__ import annotations

from rlplay.core.numbers import clean, fixed, fmt, sci


def test_rounding_noise_reads_as_zero_and_a_small_real_number_does_not():
    noise = 0.1 + 0.2 - 0.3
    assert noise != 0 and fmt(noise) == "0.00" and sci(noise) == "0"
    assert fmt(-9.094947017729282e-13) == "0.00"  # the grid world's TD error at step 1409 (test_tui_newcomer)
    assert fmt(-0.0) == "0.00" and fixed(-0.0) == "0.0" and fixed(-0.04) == "0.0" and fixed(-0.06) == "-0.1"
    assert fmt(3e-9) == "3e-09" and sci(3e-9) == "3.00e-09"  # small but real: shown
    assert fmt(-0.004) == "-0.004" and fmt(0.0049) == "0.0049" and fmt(0.005) == "0.01"  # never "-0.00"


def test_zero_is_relative_to_the_numbers_involved():
    # A difference of two returns near 1e6 carries rounding of ~1e-10: zero there, not beside 1.
    assert clean(2e-10, scale=1e6) == 0.0 and clean(2e-10) == 2e-10
    assert fmt(2e-10, scale=-1e6) == "0.00" and fmt(2e-10) == "2e-10"
    assert clean(float("nan")) != clean(float("nan"))  # not a number stays one

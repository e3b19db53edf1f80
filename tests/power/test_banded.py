"""Banded factorisations of railnet.power.banded against numpy on random band matrices."""

from __future__ import annotations

import numpy as np
import pytest

from railnet.power.banded import (
    band_add,
    band_alloc,
    band_lu,
    band_solve,
    ldl,
    ldl_solve,
    sym_add,
    sym_alloc,
    sym_to_band,
)


def _random_band(rng, n: int, kl: int, ku: int) -> np.ndarray:
    a = np.zeros((n, n))
    for i in range(n):
        for c in range(max(0, i - kl), min(n, i + ku + 1)):
            a[i, c] = rng.normal()
    return a


@pytest.mark.parametrize("n,kl,ku", [(1, 0, 0), (2, 1, 1), (7, 1, 3), (40, 4, 4), (60, 6, 2), (25, 0, 3)])
def test_band_lu_solves_and_gives_the_determinant_sign(n, kl, ku):
    rng = np.random.default_rng(n * 100 + kl * 10 + ku)
    for _ in range(5):
        a = _random_band(rng, n, kl, ku) + 0.5 * np.eye(n)
        ab = band_alloc(n, kl, ku)
        for i, c in zip(*np.nonzero(a), strict=True):
            band_add(ab, kl, ku, i, c, a[i, c])
        piv = np.zeros(n, np.int64)
        ok, neg = band_lu(ab, kl, ku, piv)
        b = rng.normal(size=n)
        x = b.copy()
        band_solve(ab, kl, ku, piv, x)
        assert ok
        np.testing.assert_allclose(x, np.linalg.solve(a, b), rtol=1e-8, atol=1e-8)
        assert (neg % 2 == 0) == (np.linalg.det(a) > 0)


def test_band_lu_reports_a_singular_matrix():
    ab = band_alloc(3, 1, 1)
    band_add(ab, 1, 1, 0, 0, 1.0)
    band_add(ab, 1, 1, 2, 2, 1.0)  # row and column 1 empty
    assert not band_lu(ab, 1, 1, np.zeros(3, np.int64))[0]


@pytest.mark.parametrize("n,k", [(1, 0), (5, 1), (50, 5)])
def test_ldl_on_positive_definite_and_rejects_indefinite(n, k):
    rng = np.random.default_rng(n + k)
    low = np.tril(_random_band(rng, n, k, 0), -1)
    a = low + low.T + (2 * k + 1.5) * np.eye(n)  # diagonally dominant: positive definite
    sb = sym_alloc(n, k)
    for i, c in zip(*np.nonzero(np.tril(a)), strict=True):
        sym_add(sb, i, c, a[i, c])
    ab, kk = sym_to_band(sb)
    assert kk == k
    full = np.zeros((n, n))
    for c in range(n):  # sym_to_band reproduces the matrix
        for i in range(max(0, c - k), min(n, c + k + 1)):
            full[i, c] = ab[c, 2 * k + i - c]
    np.testing.assert_array_equal(full, a)
    f = sb.copy()
    assert ldl(f)
    b = rng.normal(size=n)
    x = b.copy()
    ldl_solve(f, x)
    np.testing.assert_allclose(x, np.linalg.solve(a, b), rtol=1e-10, atol=1e-12)
    bad = sb.copy()
    sym_add(bad, n - 1, n - 1, -1e3)  # one negative eigenvalue
    assert not ldl(bad)

"""Banded LU factorisation with partial pivoting (compiled), for the nodal systems of the network solve.

Storage as LAPACK's gbtrf: A[i, c] lives at ``ab[kl + ku + i - c, c]`` in an array of ``2 kl + ku + 1`` rows
(the top ``kl`` rows hold the fill-in row interchanges create). Cost: factorisation O(n kl (kl + ku)), solve
O(n (2 kl + ku)); with the nodes ordered along the line the bandwidths stay near the number of tracks, so both are
linear in the number of nodes.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def band_alloc(n, kl, ku):  # pragma: no cover - compiled
    """A zero band matrix of order n with kl sub- and ku super-diagonals (plus kl rows of fill-in)."""
    return np.zeros((2 * kl + ku + 1, n))


@njit(cache=True, inline="always")
def band_add(ab, kl, ku, i, c, v):  # pragma: no cover - compiled
    """A[i, c] += v."""
    ab[kl + ku + i - c, c] += v


@njit(cache=True)
def band_lu(ab, kl, ku, piv):  # pragma: no cover - compiled
    """Factorise in place (P A = L U, partial pivoting); piv[j] = row swapped with j.

    Returns (ok, negative): ok False on an exactly zero pivot; ``negative`` counts row swaps plus negative pivots,
    so det A > 0 exactly when it is even.
    """
    n = ab.shape[1]
    kv = kl + ku
    ju = 0
    neg = 0
    for j in range(n):
        km = min(kl, n - 1 - j)
        jp = 0
        big = abs(ab[kv, j])
        for i in range(1, km + 1):
            v = abs(ab[kv + i, j])
            if v > big:
                big = v
                jp = i
        piv[j] = j + jp
        if ab[kv + jp, j] == 0.0:
            return False, neg
        ju = max(ju, min(j + ku + jp, n - 1))
        if jp != 0:
            neg += 1
            r = j + jp
            for c in range(j, ju + 1):
                tmp = ab[kv + j - c, c]
                ab[kv + j - c, c] = ab[kv + r - c, c]
                ab[kv + r - c, c] = tmp
        d = ab[kv, j]
        if d < 0.0:
            neg += 1
        for i in range(1, km + 1):
            ab[kv + i, j] /= d
        for c in range(j + 1, ju + 1):
            a = ab[kv + j - c, c]
            if a != 0.0:
                for i in range(1, km + 1):
                    ab[kv + j + i - c, c] -= ab[kv + i, j] * a
    return True, neg


@njit(cache=True)
def band_solve(ab, kl, ku, piv, b):  # pragma: no cover - compiled
    """Solve A x = b in place with the factors of :func:`band_lu`."""
    n = ab.shape[1]
    kv = kl + ku
    for j in range(n):
        r = piv[j]
        if r != j:
            tmp = b[j]
            b[j] = b[r]
            b[r] = tmp
        bj = b[j]
        if bj != 0.0:
            for i in range(1, min(kl, n - 1 - j) + 1):
                b[j + i] -= ab[kv + i, j] * bj
    for j in range(n - 1, -1, -1):
        b[j] /= ab[kv, j]
        bj = b[j]
        if bj != 0.0:
            for i in range(max(0, j - kv), j):
                b[i] -= ab[kv + i - j, j] * bj

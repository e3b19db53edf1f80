"""Banded LU factorisation with partial pivoting (compiled), for the nodal systems of the network solve.

Storage as LAPACK's gbtrf, transposed so that a column is contiguous: A[i, c] lives at ``ab[c, kl + ku + i - c]``
in an array of ``2 kl + ku + 1`` columns (the first ``kl`` hold the fill-in that row interchanges create).
Cost: factorisation O(n kl (kl + ku)), solve O(n (2 kl + ku)); with the nodes ordered along the line the
bandwidths stay near the number of tracks, so both are linear in the number of nodes.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def band_alloc(n, kl, ku):  # pragma: no cover - compiled
    """A zero band matrix of order n with kl sub- and ku super-diagonals (plus kl rows of fill-in)."""
    return np.zeros((n, 2 * kl + ku + 1))


@njit(cache=True, error_model="numpy", inline="always")
def band_add(ab, kl, ku, i, c, v):  # pragma: no cover - compiled
    """A[i, c] += v."""
    ab[c, kl + ku + i - c] += v


@njit(cache=True, error_model="numpy")
def band_lu(ab, kl, ku, piv):  # pragma: no cover - compiled
    """Factorise in place (P A = L U, partial pivoting); piv[j] = row swapped with j.

    Returns (ok, negative): ok False on an exactly zero pivot; ``negative`` counts row swaps plus negative pivots,
    so det A > 0 exactly when it is even.
    """
    n = ab.shape[0]
    kv = kl + ku
    ju = 0
    neg = 0
    for j in range(n):
        km = min(kl, n - 1 - j)
        jp = 0
        big = abs(ab[j, kv])
        for i in range(1, km + 1):
            v = abs(ab[j, kv + i])
            if v > big:
                big = v
                jp = i
        piv[j] = j + jp
        if ab[j, kv + jp] == 0.0:
            return False, neg
        ju = max(ju, min(j + ku + jp, n - 1))
        if jp != 0:
            neg += 1
            r = j + jp
            for c in range(j, ju + 1):
                tmp = ab[c, kv + j - c]
                ab[c, kv + j - c] = ab[c, kv + r - c]
                ab[c, kv + r - c] = tmp
        d = ab[j, kv]
        if d < 0.0:
            neg += 1
        for i in range(1, km + 1):
            ab[j, kv + i] /= d
        for c in range(j + 1, ju + 1):
            a = ab[c, kv + j - c]
            if a != 0.0:
                for i in range(1, km + 1):
                    ab[c, kv + j + i - c] -= ab[j, kv + i] * a
    return True, neg


@njit(cache=True, error_model="numpy")
def band_solve(ab, kl, ku, piv, b):  # pragma: no cover - compiled
    """Solve A x = b in place with the factors of :func:`band_lu`."""
    n = ab.shape[0]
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
                b[j + i] -= ab[j, kv + i] * bj
    for j in range(n - 1, -1, -1):
        b[j] /= ab[j, kv]
        bj = b[j]
        if bj != 0.0:
            for i in range(max(0, j - kv), j):
                b[i] -= ab[j, kv + i - j] * bj


# ---- symmetric band matrices: lower band stored by column, A[c + d, c] at ``sb[c, d]`` (d = 0..k)


@njit(cache=True, error_model="numpy")
def sym_alloc(n, k):  # pragma: no cover - compiled
    """A zero symmetric band matrix of order n and half-bandwidth k."""
    return np.zeros((n, k + 1))


@njit(cache=True, error_model="numpy", inline="always")
def sym_add(sb, i, c, v):  # pragma: no cover - compiled
    """A[i, c] += v and A[c, i] += v for i != c (one call per symmetric pair); A[i, i] += v."""
    if i >= c:
        sb[c, i - c] += v
    else:
        sb[i, c - i] += v


@njit(cache=True, error_model="numpy")
def ldl(sb):  # pragma: no cover - compiled
    """L D L' in place without pivoting (unit L below the diagonal, D on it); False as soon as a pivot is not
    positive, i.e. exactly when A is not positive definite (then ``sb`` is spoiled: factorise a copy)."""
    n, w = sb.shape
    k = w - 1
    for j in range(n):
        d = sb[j, 0]
        if not d > 0.0:
            return False
        km = min(k, n - 1 - j)
        for c in range(1, km + 1):
            lc = sb[j, c] / d
            if lc != 0.0:
                for r in range(c, km + 1):
                    sb[j + c, r - c] -= sb[j, r] * lc
            sb[j, c] = lc  # row j is read above only from column c on: its L entry now (one division, not two)
    return True


@njit(cache=True, error_model="numpy")
def ldl_solve(sb, b):  # pragma: no cover - compiled
    """Solve A x = b in place with the factors of :func:`ldl`."""
    n, w = sb.shape
    k = w - 1
    for j in range(n):
        bj = b[j]
        if bj != 0.0:
            for i in range(1, min(k, n - 1 - j) + 1):
                b[j + i] -= sb[j, i] * bj
    for j in range(n):
        b[j] /= sb[j, 0]
    for j in range(n - 1, -1, -1):
        acc = b[j]
        for i in range(1, min(k, n - 1 - j) + 1):
            acc -= sb[j, i] * b[j + i]
        b[j] = acc


@njit(cache=True, error_model="numpy")
def sym_to_band(sb):  # pragma: no cover - compiled
    """The general band form (for :func:`band_lu`) of a symmetric band matrix: (ab, kl = ku = k)."""
    n, w = sb.shape
    k = w - 1
    ab = band_alloc(n, k, k)
    for c in range(n):
        for d in range(min(k, n - 1 - c) + 1):
            v = sb[c, d]
            band_add(ab, k, k, c + d, c, v)
            if d > 0:
                band_add(ab, k, k, c, c + d, v)
    return ab, k

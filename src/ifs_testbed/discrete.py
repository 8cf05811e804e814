"""The response of a discrete ``StateSpace`` from rest to a known input, computed in blocks.

For a scripted input the whole response is known before it is needed (the feedforward chain of
a flight, the target's own response to the raw pilot input). Lifting: with ``x_b`` the state at
the start of block b and ``U_b`` its ``block`` input rows, ``x_{b+1} = A^L x_b + R U_b`` and
``Y_b = O x_b + T U_b`` (O = [C; CA; ...], T the block-Toeplitz matrix of D, CB, CAB, ...), so
the work is one small recursion over the blocks and two matrix products, where a per-sample
recursion (``control.forced_response``) costs about 15 µs per sample in Python. It agrees with
the per-sample recursion to rounding (tests/test_discrete.py).
"""

from __future__ import annotations

import control as ct
import numpy as np


def lifted_response(system: ct.StateSpace, u: np.ndarray, block: int = 10) -> np.ndarray:
    """Outputs (N × outputs) of the discrete ``system`` from rest, driven by the rows of ``u``
    (N × inputs): row k's output is that of sample k, before the state advances."""
    if not system.isdtime(strict=True):
        raise ValueError("lifted_response needs a discrete system (dt > 0)")
    u = np.atleast_2d(np.asarray(u, dtype=float))
    A, B, Cm, D = system.A, system.B, system.C, system.D
    n, m, p = system.nstates, system.ninputs, system.noutputs
    N = len(u)
    L = max(1, min(block, N))
    nb = -(-N // L)
    U = np.zeros((nb * L, m))
    U[:N] = u
    Ub = U.reshape(nb, L * m)  # row b: u_{bL}, ..., u_{bL+L-1}
    Obs = np.empty((L * p, n))
    Ak = np.eye(n)
    markov = [D]  # D, CB, CAB, CA²B, ...
    for j in range(L):
        Obs[j * p : (j + 1) * p] = Cm @ Ak
        if j + 1 < L:
            markov.append(Cm @ Ak @ B)
        Ak = A @ Ak
    AL = Ak
    lag = np.arange(L)[:, None] - np.arange(L)[None, :]  # j - i
    T4 = np.where((lag >= 0)[:, :, None, None], np.stack(markov)[np.maximum(lag, 0)], 0.0)
    T = T4.transpose(0, 2, 1, 3).reshape(L * p, L * m)
    R = np.empty((n, L * m))
    Ak = np.eye(n)
    for i in range(L - 1, -1, -1):
        R[:, i * m : (i + 1) * m] = Ak @ B
        Ak = A @ Ak
    X = np.empty((nb, n))
    x = np.zeros(n)
    for b in range(nb):
        X[b] = x
        x = AL @ x + R @ Ub[b]
    return (X @ Obs.T + Ub @ T.T).reshape(nb * L, p)[:N]

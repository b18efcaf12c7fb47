"""Non-negative least squares for the NDF texels with a smoothness prior.

Per channel: minimize ‖A p − r‖² + λ² ‖D p‖² subject to p ≥ 0 (`system`: A, r; D the neighbour
differences, DᵀD = L the disk's graph Laplacian), on the normal equations (AᵀA + λ²L) p = Aᵀr by an
active set: solve on the free texels (sparse LU), clamp the negative ones to 0 and free the clamped
ones whose gradient points inwards, until no texel changes sides (Lawson–Hanson's conditions, in
blocks) or for at most MAX_ACTIVE_SET_ROUNDS rounds: later rounds only move texels near 0 at a
lobe's edge (the star example, 256² image, 128² NDF: 28 rounds to the exact optimum, whose re-render
PSNR the 8-round one matches to 5 digits, in 11 s instead of 47 s on 2 cores).
λ = smooth × the RMS norm of A's columns over the texels the image sees, so `smooth` is relative:
independent of the image's brightness and of the NDF's size (docs/model.md, "Paint by example").
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.sparse as sparse
from scipy.sparse.linalg import spsolve

from .system import LinearSystem, difference_operator

DEFAULT_SMOOTH = 0.01
MAX_ACTIVE_SET_ROUNDS = 8
SEEN_WEIGHT = 0.5
"""A texel is constrained by the image when pixels' bilinear weights on it sum to at least this."""
Progress = Callable[[float, str], None]
"""Called before each active-set round with (fraction of the solve's most rounds, a phrase); may raise to stop."""


@dataclass(frozen=True)
class Solution:
    """The texels inside the disk per channel (3, unknowns), the λ used, the data residual
    ‖A p − r‖ / ‖r‖ over every channel, and which texels the image constrains."""

    texels: np.ndarray
    smooth_weight: float
    relative_residual: float
    constrained: np.ndarray


def solve(system: LinearSystem, smooth: float = DEFAULT_SMOOTH, progress: Progress | None = None) -> Solution:
    """Solve every channel; `smooth` is the relative weight of the prior (module docstring); `progress`
    hears of every round (a channel that converges early skips the rest of its share)."""
    constrained = system.seen >= SEEN_WEIGHT
    differences = difference_operator(system.unknowns)
    column_norms = np.sqrt(np.asarray(sum(m.multiply(m).sum(axis=0) for m in system.matrices)).ravel() / 3.0)
    scale = float(np.sqrt(np.mean(column_norms[constrained] ** 2))) if np.any(constrained) else 1.0
    weight = smooth * scale
    laplacian = (differences.T @ differences) * weight**2
    texels, residual, total = [], 0.0, 0.0
    free = None
    channels = len(system.matrices)
    for channel, (matrix, rhs) in enumerate(zip(system.matrices, system.rhs)):

        def on_round(index: int, channel: int = channel) -> None:
            if progress is not None:
                fraction = (channel + index / MAX_ACTIVE_SET_ROUNDS) / channels
                progress(fraction, f"solving channel {channel + 1} of {channels}, active-set round {index + 1}")

        x = nonnegative_solve((matrix.T @ matrix + laplacian).tocsc(), matrix.T @ rhs, free, on_round)
        free = x > 0  # the channels' lobes mostly share their support: the next starts from this one's
        texels.append(x)
        residual += float(np.sum((matrix @ x - rhs) ** 2))
        total += float(np.sum(rhs**2))
    return Solution(np.array(texels), weight, float(np.sqrt(residual / max(total, 1e-300))), constrained)


def nonnegative_solve(
    normal: sparse.csc_matrix,
    rhs: np.ndarray,
    free: np.ndarray | None = None,
    on_round: Callable[[int], None] | None = None,
) -> np.ndarray:
    """argmin ½ xᵀ N x − rhsᵀ x over x ≥ 0 for a symmetric positive definite N, by a blocked active set
    started from the `free` variables (default: all); the last round's solution clamped at 0 when the
    rounds run out (module docstring). `on_round(index)` is called before each round."""
    free = np.ones(len(rhs), dtype=bool) if free is None else free.copy()
    x = np.zeros(len(rhs))
    for index in range(MAX_ACTIVE_SET_ROUNDS):
        if on_round is not None:
            on_round(index)
        x = np.zeros(len(rhs))
        if np.any(free):
            x[free] = np.atleast_1d(spsolve(normal[free][:, free].tocsc(), rhs[free]))
        negative = free & (x < 0)
        gradient = normal @ np.maximum(x, 0.0) - rhs
        entering = ~free & (gradient < -1e-12 * max(float(np.abs(rhs).max()), 1e-300))
        if not np.any(negative) and not np.any(entering):
            break
        free = (free & ~negative) | entering
    return np.maximum(x, 0.0)

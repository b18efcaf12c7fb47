"""Image error measures used by tests, the bench and the editor's trade panel."""

from __future__ import annotations

import numpy as np

from .colour import display_values


def psnr(test_display: np.ndarray, reference_display: np.ndarray) -> float:
    """PSNR in dB of display values in [0, 1]; inf when identical."""
    mse = float(np.mean((np.asarray(test_display, np.float64) - np.asarray(reference_display, np.float64)) ** 2))
    return float("inf") if mse == 0.0 else 10.0 * np.log10(1.0 / mse)


def error_stats(test_rgba: np.ndarray, reference_rgba: np.ndarray, exposure: float = 0.0) -> dict[str, float]:
    """PSNR on display values plus mean / p99 / max absolute linear error and NaN/Inf count."""
    test = np.asarray(test_rgba, np.float64)[..., :3]
    reference = np.asarray(reference_rgba, np.float64)[..., :3]
    nonfinite = int(np.count_nonzero(~np.isfinite(test)))
    clean = np.nan_to_num(test, nan=0.0, posinf=0.0, neginf=0.0)
    absolute = np.abs(clean - reference)
    return {
        "psnr_db": psnr(display_values(clean, exposure), display_values(reference, exposure)),
        "mean_abs": float(absolute.mean()),
        "p99_abs": float(np.percentile(absolute, 99)),
        "max_abs": float(absolute.max()),
        "nonfinite": nonfinite,
    }

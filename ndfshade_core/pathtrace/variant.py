"""The Mitsuba 3 variant the path tracer runs in: `llvm_ad_rgb` (vectorised, every core) where a
usable LLVM is found, else `scalar_rgb` (one ray at a time; slower, the same estimator).

Dr.Jit 1.5 emits IR that LLVM 15 cannot compile (Debian 12's default libLLVM: it aborts the
process), so the newest libLLVM of at least MIN_LLVM on the system is handed to Dr.Jit
(DRJIT_LIBLLVM_PATH, unless already set); without one the variant is `scalar_rgb`.
NDFSHADE_MITSUBA_VARIANT forces a variant. The BSDF is Python code calling numpy (`bsdf`), so
Dr.Jit's symbolic loops and calls are turned off: the integrator then runs wavefront by wavefront
and hands the BSDF concrete arrays.
"""

from __future__ import annotations

import functools
import glob
import os
import re

MIN_LLVM = 16
VARIANTS = ("llvm_ad_rgb", "scalar_rgb")
LIBRARY_PATTERNS = ("/usr/lib/*/libLLVM*.so*", "/usr/lib/llvm-*/lib/libLLVM*.so*", "/usr/lib64/libLLVM*.so*")


def newest_llvm() -> str | None:
    """The path of the newest libLLVM of version ≥ MIN_LLVM in the system's library folders, or None."""
    found: list[tuple[int, str]] = []
    for pattern in LIBRARY_PATTERNS:
        for path in glob.glob(pattern):
            match = re.search(r"libLLVM(?:-|\.so\.)(\d+)", os.path.basename(path))
            if match and int(match.group(1)) >= MIN_LLVM:
                found.append((int(match.group(1)), path))
    return max(found)[1] if found else None


@functools.cache
def select_variant() -> str:
    """Set and return the variant (module docstring); the same for the whole process."""
    variant = os.environ.get("NDFSHADE_MITSUBA_VARIANT")
    if variant is None:
        library = os.environ.get("DRJIT_LIBLLVM_PATH") or newest_llvm()
        if library is not None:
            os.environ["DRJIT_LIBLLVM_PATH"] = library  # before Dr.Jit loads LLVM
        variant = "llvm_ad_rgb" if library is not None else "scalar_rgb"
    if variant not in VARIANTS:
        raise ValueError(f"NDFSHADE_MITSUBA_VARIANT must be one of {', '.join(VARIANTS)}")
    import drjit as dr
    import mitsuba as mi

    mi.set_variant(variant)
    dr.set_flag(dr.JitFlag.SymbolicLoops, False)
    dr.set_flag(dr.JitFlag.SymbolicCalls, False)
    return variant

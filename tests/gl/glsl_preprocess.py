"""Expand a GLSL source's preprocessor directives with the system C preprocessor.

GLSL's #if/#ifdef/#define semantics are C's, so `cpp` shows exactly which code a variant
compiles; the `#version` line (not a C directive) is dropped first.
"""

from __future__ import annotations

import re
import shutil
import subprocess


def expand(source: str) -> str:
    """The source after preprocessing, comments removed (fails loudly without `cpp`)."""
    cpp = shutil.which("cpp")
    assert cpp, "the C preprocessor `cpp` (gcc) is needed to expand GLSL in tests"
    body = "\n".join(line for line in source.splitlines() if not line.startswith("#version"))
    result = subprocess.run(
        [cpp, "-P", "-undef", "-nostdinc", "-x", "c", "-"], input=body, capture_output=True, text=True, check=True
    )
    return result.stdout


def identifiers(source: str) -> set[str]:
    """Every identifier token in a (preprocessed) source."""
    return set(re.findall(r"[A-Za-z_][A-Za-z_0-9]*", source))

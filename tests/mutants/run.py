"""Mutation check of the model: does each known-wrong model fail a test in core, GL and JS?

Each mutant is a small text edit of the model (a factor dropped, a sign flipped). For every
suite it applies to, the edit is made in a temporary copy of the tree (never the working
tree) and that suite's model tests run there. The table says how many tests failed and
the first of them, or SURVIVED. The columns:

  core  the edit in the Python model (ndfshade_core), tests/core and tests/vectors;
  GL    the edit in the GLSL model (static/shaders), the GL tests, which compare with the
        Python model; NDF normalization has no GLSL, so its mutant edits the Python code
        that feeds the GL textures and the GL tests must see its absolute scale; the auto
        tier's mutant edits auto.py, whose tests render;
  JS    the edit in the browser's ports (static/js/ndf), the node tests; the browser's
        shading is the same GLSL as the GL column, so only lookup and normalization apply;
  pathtraced  the edit in the reference's own code, the path tracer's cross-check against it.

An unmutated copy runs first; if a suite fails there, the table would mean nothing, so the
script stops. Usage: python tests/mutants/run.py [--only NAME] (`make mutants`).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SUITES = {
    "core": [
        sys.executable,
        "-m",
        "pytest",
        "-q",
        "-p",
        "no:cacheprovider",
        "tests/core/test_shading.py",
        "tests/core/test_reference.py",
        "tests/core/test_ndf_normalize.py",
        "tests/core/test_frame.py",
        "tests/core/test_albedo.py",
        "tests/vectors",
        "tests/gl/test_shader_variants.py",
        "tests/core/test_masking.py",
        "tests/core/test_environment_lighting.py",
        "tests/core/test_environment_convergence.py",
    ],
    "GL": [
        sys.executable,
        "-m",
        "pytest",
        "-q",
        "-p",
        "no:cacheprovider",
        "tests/gl/test_closed_form.py",
        "tests/gl/test_render_tiers.py",
        "tests/gl/test_isotropy.py",
        "tests/gl/test_seed_figure3.py",
        "tests/gl/test_albedo_render.py",
        "tests/gl/test_environment_estimator.py",
        "tests/gl/test_auto_tier.py",
        "tests/gl/test_ndf_masking.py",
        "tests/gl/test_auto_environment.py",
        "tests/gl/test_environment_gl.py::test_a_uniform_map_of_any_size_lights_the_diffuse_term_to_kd",
    ],
    "JS": ["node", "--test", "tests/js/"],
    # the path tracer (Mitsuba 3, the same model through its BSDF) cross-checks the reference's own integrals
    "pathtraced": [
        sys.executable,
        "-m",
        "pytest",
        "-q",
        "-p",
        "no:cacheprovider",
        "tests/pathtrace/test_crosscheck.py",
    ],
}


@dataclass(frozen=True)
class Edit:
    """Replace every occurrence of `old` by `new` in `path` (which must contain `old`)."""

    path: str
    old: str
    new: str


@dataclass(frozen=True)
class Mutant:
    name: str
    edits: dict[str, tuple[Edit, ...]] = field(default_factory=dict)


SHADING, MODEL = "ndfshade_core/shading.py", "static/shaders/model.glsl"
PROJECTION, SAMPLING_JS = "ndfshade_core/ndf/projection.py", "static/js/ndf/sampling.js"
NORMALIZE, NORMALIZE_JS = "ndfshade_core/ndf/normalize.py", "static/js/ndf/normalize.js"
AUTO, MASKING = "ndfshade_core/render/auto.py", "ndfshade_core/ndf/masking.py"
BRDF_JS = "static/js/analysis/brdf.js"
LIGHTING, PREFILTER, PREFILTER_JS = (
    "ndfshade_core/environment/lighting.py",
    "ndfshade_core/environment/prefilter.py",
    "static/js/env/prefilter.js",
)
QUADRATURE = "ndfshade_core/render/environment_quadrature.py"
SHADERS, VARIANT_JS, ENV_GLSL = "ndfshade_core/render/shaders.py", "static/js/gl/variant.js", "static/shaders/env.glsl"
# dω = dx dy: normalize ∫ p (n·h) dx dy instead of ∫ p (n·h) dω = ∫ p dx dy
Z_PY = (
    "(1.0 - sum(c * c for c in __import__('ndfshade_core.ndf.projection', fromlist=['x'])"
    ".pixel_centres(height, width))).clip(0).ravel() ** 0.5"
)
DOMEGA_PY = Edit(
    NORMALIZE,
    "channel_sums = _flat_weights(height, width) @ flat",
    f"channel_sums = (_flat_weights(height, width) * {Z_PY}) @ flat",
)

MUTANTS = [
    Mutant(
        "G without the 2",
        {
            "core": (
                Edit(
                    SHADING,
                    "np.minimum(2.0 * nh * nv / hv, 2.0 * nh * nl / hv)",
                    "np.minimum(nh * nv / hv, nh * nl / hv)",
                ),
            ),
            "GL": (Edit(MODEL, "min(2.0 * nh * nv / hv, 2.0 * nh * nl / hv)", "min(nh * nv / hv, nh * nl / hv)"),),
        },
    ),
    Mutant(
        "S without pi",
        {
            "core": (Edit(SHADING, "denominator = c * np.maximum", "denominator = np.maximum"),),
            "GL": (Edit(MODEL, "(g / (SPECULAR_CONSTANT * max(nl, EPSILON)", "(g / (max(nl, EPSILON)"),),
        },
    ),
    Mutant(
        "microfacet convention keeps pi",
        {
            "core": (Edit(SHADING, '"microfacet": 4.0}', '"microfacet": np.pi}'),),
            "GL": (Edit(MODEL, "const float SPECULAR_CONSTANT = 4.0;", "const float SPECULAR_CONSTANT = PI;"),),
        },
    ),
    Mutant(
        "F exponent 4",
        {"core": (Edit(SHADING, "m ** 5", "m ** 4"),), "GL": (Edit(MODEL, "(m2 * m2 * m)", "(m2 * m2)"),)},
    ),
    Mutant(
        "diffuse without 1/pi",
        {
            "core": (Edit(SHADING, "return kd / np.pi * li", "return kd * li"),),
            "GL": (Edit(MODEL, "return kd / PI * li", "return kd * li"),),
        },
    ),
    Mutant(
        "ambient per light",
        {
            "core": (Edit(SHADING, "out += diffuse(n, l, li, kd)", "out += diffuse(n, l, li, kd) + ka"),),
            "GL": (
                Edit(
                    "static/shaders/ndf.frag",
                    "colour += diffuseTerm(n, l, li, kd);",
                    "colour += diffuseTerm(n, l, li, kd) + u_ka;",
                ),
            ),
        },
    ),
    Mutant(
        "NDF row flip (y -> -y)",
        {
            "core": (Edit(PROJECTION, "(1.0 - y) * 0.5", "(1.0 + y) * 0.5"),),
            "GL": (Edit(MODEL, "vec2(xy.x + 1.0, 1.0 - xy.y)", "vec2(xy.x + 1.0, 1.0 + xy.y)"),),
            "JS": (Edit(SAMPLING_JS, "((1 - y) / 2) * height", "((1 + y) / 2) * height"),),
        },
    ),
    Mutant(
        "NDF column flip (x -> -x)",
        {
            "core": (Edit(PROJECTION, "return (x + 1.0) * 0.5", "return (1.0 - x) * 0.5"),),
            "GL": (Edit(MODEL, "vec2(xy.x + 1.0, 1.0 - xy.y)", "vec2(1.0 - xy.x, 1.0 - xy.y)"),),
            "JS": (Edit(SAMPLING_JS, "((x + 1) / 2) * width", "((1 - x) / 2) * width"),),
        },
    ),
    Mutant(
        "b = t x n",
        {
            "core": (Edit("ndfshade_core/mesh/frame.py", "return np.cross(n, t)", "return np.cross(t, n)"),),
            "GL": (
                Edit("static/shaders/ndf.frag", "vec3 b = cross(n, t);", "vec3 b = cross(t, n);"),
                Edit("static/shaders/ndf.vert", "vec3 b = cross(n, t);", "vec3 b = cross(t, n);"),
            ),
        },
    ),
    Mutant(
        "d omega = dx dy",
        {
            "core": (DOMEGA_PY,),
            "GL": (DOMEGA_PY,),
            "JS": (
                Edit(
                    NORMALIZE_JS,
                    "sums[c] += weights[p] * v;",
                    "sums[c] += weights[p] * v * Math.sqrt(Math.max(0, 1 - ((2 * (p % width) + 1) / width - 1) ** 2 "
                    "- (1 - (2 * Math.floor(p / width) + 1) / height) ** 2));",
                ),
            ),
        },
    ),
    # issue 28, item 8: the outside review's survivors
    Mutant(
        "Fresnel dropped when f0 >= 0.98",
        {
            "core": (Edit(SHADERS, "any(c != 1 for c in f0)", "any(c < 0.98 for c in f0)"),),
            "JS": (Edit(VARIANT_JS, "f0.some((c) => c !== 1)", "f0.some((c) => c < 0.98)"),),
        },
    ),
    Mutant(
        "lights and coefficients <= 1e-3 dropped",
        {
            "core": (
                Edit(SHADERS, "c != 0 for c in", "c > 1e-3 for c in"),
                Edit(SHADERS, "environment_intensity != 0", "environment_intensity > 1e-3"),
            ),
            "JS": (
                Edit(VARIANT_JS, "(c) => c !== 0", "(c) => c > 1e-3"),
                Edit(VARIANT_JS, "environmentIntensity !== 0", "environmentIntensity > 1e-3"),
            ),
        },
    ),
    Mutant(
        "environment sample sum over N + 1",
        {"GL": (Edit(ENV_GLSL, "colour += ks * sum / count;", "colour += ks * sum / (count + 1.0);"),)},
    ),
    Mutant("irradiance read unturned", {"GL": (Edit(ENV_GLSL, "envTexcoord(envLocal(n))", "envTexcoord(n)"),)}),
    # G1 = cos θ / ∫ max(0, k·h) p dω, the form before Smith's 1/(1+Λ): above 1 for an off-centre NDF
    Mutant(
        "masking by the facing projected area",
        {
            "core": (
                Edit(
                    MASKING,
                    "away = projected - (np.sin(theta) * mu.sum() + np.cos(theta) * mass)",
                    "away = projected - np.cos(theta) * mass",
                ),
            )
        },
    ),
    Mutant(
        "G1 table read unclamped",
        {
            "core": (
                Edit(
                    SHADING,
                    "np.clip(np.asarray(table, dtype=np.float64), 0.0, 1.0)",
                    "np.asarray(table, dtype=np.float64)",
                ),
            ),
            "GL": (
                Edit(
                    MODEL,
                    "clamp(texelFetch(u_g1_table, ivec2(column, row), 0).r, 0.0, 1.0)",
                    "texelFetch(u_g1_table, ivec2(column, row), 0).r",
                ),
                Edit(MODEL, "clamp(u_g1[index], 0.0, 1.0)", "u_g1[index]"),
                Edit(MODEL, "clamp(u_g1[index + 1], 0.0, 1.0)", "u_g1[index + 1]"),
            ),
            "JS": (Edit(BRDF_JS, "const unit = (g) => Math.min(Math.max(g, 0), 1);", "const unit = (g) => g;"),),
        },
    ),
    # issue 28, items 3-4: a coarse map's power at its texel centres, a sun as a point light
    Mutant(
        "coarse map not supersampled",
        {
            "core": (
                Edit(
                    LIGHTING,
                    "fine = supersampled(smooth, DIFFUSE_GRID_HEIGHT, 2 * DIFFUSE_GRID_HEIGHT)",
                    "fine = np.asarray(smooth, dtype=np.float64)",
                ),
                Edit(
                    PREFILTER,
                    "radiance = supersampled(radiance, BLOCK_ROWS, BLOCK_COLUMNS)",
                    "radiance = np.asarray(radiance, dtype=np.float64)",
                ),
            ),
            "GL": (
                Edit(
                    PREFILTER,
                    "radiance = supersampled(radiance, BLOCK_ROWS, BLOCK_COLUMNS)",
                    "radiance = np.asarray(radiance, dtype=np.float64)",
                ),
            ),
            "JS": (Edit(PREFILTER_JS, "if (size >= minimum) return 1;", "return 1;"),),
        },
    ),
    # issue 26: the reference's reflection Jacobian dω_l = 4(h·v) dω_h halved; only an independent renderer sees it
    Mutant(
        "environment reflection Jacobian 2(h.v)",
        {
            "pathtraced": (
                Edit(QUADRATURE, "jacobian = 4.0 * np.maximum(hv, 0.0)", "jacobian = 2.0 * np.maximum(hv, 0.0)"),
            )
        },
    ),
    Mutant(
        "sparse texels as point lights",
        {"core": (Edit(QUADRATURE, "return 1 if k <= 1 else min(SPARSE_MAX_SUBDIVISIONS, k + k % 2)", "return 1"),)},
    ),
    Mutant(
        "environment reference N cut from 1024 to 256",
        {"GL": (Edit(AUTO, "ENV_REFERENCE_SAMPLES = 1024 ", "ENV_REFERENCE_SAMPLES = 256  "),)},
    ),
    # auto trusts every prediction, and a view with nothing sampled reads 130 dB (the old blind spot)
    Mutant(
        "auto never confirming",
        {
            "GL": (
                Edit(
                    AUTO,
                    "return estimate is None or budget_db - CONFIRM_DB <= estimate < budget_db + CONFIRM_DB",
                    "return False",
                ),
                Edit(
                    AUTO,
                    "elif estimate is not None and estimate >= budget_db:",
                    "elif (130.0 if estimate is None else estimate) >= budget_db:",
                ),
            )
        },
    ),
]


def copy_tree(destination: Path) -> None:
    """Tracked and untracked-but-not-ignored files, plus `ndfshade_static` → static/ so the
    copy's shaders, not the editable install's, are what the code loads."""
    listed = (
        subprocess.run(
            ["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT, check=True, capture_output=True
        )
        .stdout.decode()
        .split("\0")
    )
    for name in filter(None, listed):
        source = ROOT / name
        if source.is_file():
            target = destination / name
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target)
    (destination / "ndfshade_static").symlink_to("static", target_is_directory=True)  # relative: copies keep it


def apply(tree: Path, edits: tuple[Edit, ...]) -> None:
    for edit in edits:
        path = tree / edit.path
        text = path.read_text(encoding="utf-8")
        if edit.old not in text:
            raise SystemExit(f"mutant edit no longer applies: {edit.old!r} not in {edit.path}")
        path.write_text(text.replace(edit.old, edit.new), encoding="utf-8")


def run_suite(tree: Path, suite: str) -> tuple[bool, str]:
    """(passed, "N failed, e.g. <first failing test>" or the error's last line)."""
    env = {**os.environ, "PYTHONPATH": str(tree), "PYOPENGL_PLATFORM": "egl", "PYTHONDONTWRITEBYTECODE": "1"}
    result = subprocess.run(SUITES[suite], cwd=tree, env=env, capture_output=True, text=True)
    output = result.stdout + result.stderr
    if result.returncode == 0:
        return True, ""
    failed = re.findall(r"^FAILED (\S+)", output, re.M) or re.findall(r"^not ok \d+ - (.+)$", output, re.M)
    if not failed:
        return False, f"exit {result.returncode}: " + output.strip().splitlines()[-1]
    return False, f"{len(failed)} failed, e.g. {failed[0].split('::')[-1]}"


def check_copy_is_used(tree: Path) -> None:
    probe = "import ndfshade_core, ndfshade_core.assets as a; print(ndfshade_core.__file__); print(a.static_dir())"
    out = subprocess.run(
        [sys.executable, "-c", probe],
        cwd=tree,
        env={**os.environ, "PYTHONPATH": str(tree)},
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    if not all(Path(p).resolve().is_relative_to(tree.resolve()) for p in out):
        raise SystemExit(f"the copy would import the installed code, not its own: {out}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--only", action="append", help="run only the mutants whose names contain this text (repeatable)"
    )
    args = parser.parse_args()
    mutants = [m for m in MUTANTS if not args.only or any(text in m.name for text in args.only)]
    with tempfile.TemporaryDirectory(prefix="ndfshade-mutants-") as scratch:
        baseline = Path(scratch) / "baseline"
        copy_tree(baseline)
        check_copy_is_used(baseline)
        for suite in SUITES:
            passed, detail = run_suite(baseline, suite)
            if not passed:
                raise SystemExit(f"the unmutated {suite} suite fails ({detail}); fix that first")
        rows = []
        for index, mutant in enumerate(mutants):
            cells = []
            for suite in SUITES:
                if suite not in mutant.edits:
                    cells.append("n/a")
                    continue
                tree = Path(scratch) / f"m{index}-{suite}"
                shutil.copytree(baseline, tree, symlinks=True)
                apply(tree, mutant.edits[suite])
                passed, detail = run_suite(tree, suite)
                shutil.rmtree(tree)
                cells.append("SURVIVED" if passed else detail)
                print(f"{mutant.name:28} {suite:4} {cells[-1]}", file=sys.stderr, flush=True)
            rows.append((mutant.name, cells))
    print("| mutant | " + " | ".join(SUITES) + " |")
    print("|---|" + "---|" * len(SUITES))
    for name, cells in rows:
        print(f"| {name} | " + " | ".join(cells) + " |")
    if any("SURVIVED" in cells for _, cells in rows):
        sys.exit(1)


if __name__ == "__main__":
    main()

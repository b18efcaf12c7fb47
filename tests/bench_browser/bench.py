"""Browser benchmark (not a test): per-tier editor frame time at 1280×720 for the 40k-vertex
sphere and the cloth mesh beside three.js MeshStandardMaterial on the same mesh, camera and
resolution in the same Chromium, paint stroke → updated frame latency in frames, and the sphere
under a builtin environment at N = 16, 64, 256 samples beside MeshPhysicalMaterial with a PMREM.

    npm install --prefix tests/bench_browser     # three.js, this benchmark's only dependency
    .venv/bin/python tests/bench_browser/bench.py [--frames N] [--json out.json]
        [--environment-only] [--env-rounds N]

Prints a table of median frame times (each frame waited for by a one-pixel read-back) and the ratios
tier/three.js. Numbers are from one run on one machine; compare ratios, not absolute times.
"""

from __future__ import annotations

import argparse
import base64
import json
import sys
import tempfile
from pathlib import Path

import httpx
from playwright.sync_api import sync_playwright

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests/, for `live_server`, as pytest makes it
from browser.pages import CHROMIUM, LAUNCH_FLAGS  # noqa: E402  (the browser suite's Chromium and flags)
from live_server import start_server  # noqa: E402

HERE = Path(__file__).resolve().parent
MESHES = {"sphere": {"subdivisions": 6}, "cloth": {}}
TIERS = ("ndf", "vertex", "pixel")
WIDTH, HEIGHT = 1280, 720
BASELINE_ORIGIN = "http://three.bench.invalid/"
BASELINE_LIGHT = {"type": "directional", "vector": [1, 1, 1], "color": [1, 1, 1], "intensity": 2}


def serve_baseline_files(route) -> None:
    """Answer the baseline page's requests from this folder (three.js from node_modules)."""
    relative = route.request.url[len(BASELINE_ORIGIN) :].split("?")[0] or "three.html"
    path = (HERE / relative).resolve()
    if HERE not in path.parents or not path.is_file():
        route.fulfill(status=404, body="not found")
        return
    kind = "text/html" if path.suffix == ".html" else "text/javascript"
    route.fulfill(status=200, body=path.read_bytes(), headers={"content-type": kind})


NDFS = {
    "isotropic Beckmann": ("beckmann", {"mx": 0.3, "my": 0.3}),
    "anisotropic GGX": ("ggx", {"ax": 0.15, "ay": 0.45}),
}


def median(values: list[float]) -> float:
    ordered = sorted(values)
    return ordered[len(ordered) // 2]


def frame_times(browser, url: str, rounds: int, frames: int) -> dict:
    """Per mesh: three.js and every (NDF, tier) of the editor, measured in interleaved rounds
    so load from other processes on the machine hits all of them alike."""
    editor = browser.new_page(viewport={"width": 1600, "height": 900})
    editor.goto(url)
    editor.wait_for_function("() => !!window.ndfshade", timeout=180_000)
    editor.evaluate("([w, h]) => window.ndfshade.setCanvasSize(w, h)", [WIDTH, HEIGHT])
    # like for like with three-baseline.js: its one light, and no tone map (three.js' NoToneMapping)
    editor.evaluate(
        "(l) => window.ndfshade.setState({scene: {lights: [l]}, render: {toneMap: 'linear'}})", BASELINE_LIGHT
    )
    three = browser.new_page(viewport={"width": 1300, "height": 760})
    three.route(BASELINE_ORIGIN + "**", serve_baseline_files)
    three.goto(BASELINE_ORIGIN + "three.html")
    three.wait_for_function("() => window.threeReady === true", timeout=180_000)
    results = {}
    for mesh, params in MESHES.items():
        query = "&".join(f"{k}={v}" for k, v in params.items())
        response = httpx.get(f"{url}api/builtin-meshes/{mesh}?attributes=normal&{query}", timeout=120)
        if response.status_code != 200:
            raise SystemExit(f"the server could not pack {mesh}: {response.text}")
        packed = response.content
        three.evaluate("(b) => window.threeBench.load(b)", base64.b64encode(packed).decode())
        editor.evaluate("(m) => window.ndfshade.setState({scene: {mesh: {builtin: m}}})", mesh)
        editor.evaluate("() => window.ndfshade.idle()")
        samples: dict[str, list[float]] = {"three.js": []}
        for _ in range(rounds):
            samples["three.js"].append(three.evaluate("(n) => window.threeBench.time(n)", frames))
            for label, (preset, preset_params) in NDFS.items():
                editor.evaluate("([p, q]) => window.ndfshade.loadPreset(p, q)", [preset, preset_params])
                editor.evaluate("() => window.ndfshade.idle()")
                for tier in TIERS:
                    time_ms = editor.evaluate("([t, n]) => window.ndfshade.benchFrame(t, n)", [tier, frames])
                    samples.setdefault(f"{label}/{tier}", []).append(time_ms)
        results[mesh] = {
            "vertices": editor.evaluate("() => window.ndfshade.getState().meshVertexCount"),
            **{key: median(values) for key, values in samples.items()},
        }
    latency = stroke_latency(editor)
    editor.close()
    three.close()
    return results, latency


ENV_BUILTIN = "studio"
ENV_SAMPLES = (16, 64, 256)
ENV_TIER = "pixel"
# an isotropic GGX lobe, so that three.js' PMREM (prefiltered for GGX) shows the same lobe: roughness = √α
ENV_ALPHA = 0.3
# the view holds the prefiltered build of the lobe it draws (app/prefiltered-view.js)
PREFILTER_CURRENT = "() => { const p = window.ndfshade.prefilter(); return p.drawable && p.current; }"


def environment_frame_times(browser, url: str, rounds: int, frames: int) -> dict:
    """The sphere under a builtin environment and the baseline's light: the editor's pixel tier at each N and
    prefiltered, and lights only, against three.js MeshPhysicalMaterial with a PMREM of the same radiance, in
    interleaved rounds."""
    radiance = httpx.get(f"{url}api/builtin-environments/{ENV_BUILTIN}/radiance", timeout=120)
    packed = httpx.get(f"{url}api/builtin-meshes/sphere?attributes=normal&subdivisions=6", timeout=120)
    if radiance.status_code != 200 or packed.status_code != 200:
        raise SystemExit(
            f"the server could not send the environment or the sphere: {radiance.text[:200]} {packed.text[:200]}"
        )
    editor = browser.new_page(viewport={"width": 1600, "height": 900})
    editor.goto(url)
    editor.wait_for_function("() => !!window.ndfshade", timeout=180_000)
    editor.evaluate("([w, h]) => window.ndfshade.setCanvasSize(w, h)", [WIDTH, HEIGHT])
    # like for like with three.js: the baseline's one light (the editor needs one), no background drawn, no tone map
    environment = {"builtin": ENV_BUILTIN, "image": None, "intensity": 1, "rotationDeg": 0, "background": "colour"}
    editor.evaluate(
        "([l, e]) => window.ndfshade.setState({scene: {mesh: {builtin: 'sphere'}, lights: [l], environment: e},"
        " render: {toneMap: 'linear', tier: 'pixel'}})",
        [BASELINE_LIGHT, environment],
    )
    editor.evaluate("(a) => window.ndfshade.loadPreset('ggx', {ax: a, ay: a})", ENV_ALPHA)
    editor.evaluate("() => window.ndfshade.idle()")
    if not editor.evaluate("() => window.ndfshade.getState().variant.environment"):
        raise SystemExit("the editor did not light the sphere with the environment")
    three = browser.new_page(viewport={"width": 1300, "height": 760})
    three.route(BASELINE_ORIGIN + "**", serve_baseline_files)
    three.goto(BASELINE_ORIGIN + "three.html")
    three.wait_for_function("() => window.threeReady === true", timeout=180_000)
    three.evaluate("(b) => window.threeBench.load(b)", base64.b64encode(packed.content).decode())
    pmrem_ms = three.evaluate(
        "([b, r]) => window.threeBench.useEnvironment(b, r)",
        [base64.b64encode(radiance.content).decode(), ENV_ALPHA**0.5],
    )
    samples: dict[str, list[float]] = {"three.js": []}
    for _ in range(rounds):
        samples["three.js"].append(three.evaluate("(n) => window.threeBench.time(n)", frames))
        for n in ENV_SAMPLES:
            editor.evaluate("(n) => window.ndfshade.setState({render: {envSamples: n, envMethod: 'sampled'}})", n)
            editor.evaluate("() => window.ndfshade.idle()")
            samples.setdefault(n, []).append(
                editor.evaluate("([t, n]) => window.ndfshade.benchFrame(t, n)", [ENV_TIER, frames])
            )
        editor.evaluate("() => window.ndfshade.setState({render: {envMethod: 'prefiltered'}})")
        editor.wait_for_function(PREFILTER_CURRENT, timeout=120_000)
        editor.evaluate("() => window.ndfshade.idle()")
        samples.setdefault("prefiltered", []).append(
            editor.evaluate("([t, n]) => window.ndfshade.benchFrame(t, n)", [ENV_TIER, frames])
        )
        build = editor.evaluate("() => window.ndfshade.benchPrefilter()")
        samples.setdefault("build", []).append(build["workerMs"])
        samples.setdefault("build_gpu", []).append(build["gpuMs"])
        editor.evaluate("() => window.ndfshade.setState({scene: {environment: null}})")
        editor.evaluate("() => window.ndfshade.idle()")
        samples.setdefault("lights only", []).append(
            editor.evaluate("([t, n]) => window.ndfshade.benchFrame(t, n)", [ENV_TIER, frames])
        )
        editor.evaluate("(e) => window.ndfshade.setState({scene: {environment: e}})", environment)
        editor.evaluate("() => window.ndfshade.idle()")
    editor.close()
    three.close()
    return {"pmrem_build_ms": pmrem_ms, **{str(key): median(values) for key, values in samples.items()}}


def stroke_latency(page) -> dict:
    """Drag across the paint canvas with the real mouse; frames until each edit is drawn."""
    page.evaluate("() => window.ndfshade.setState({scene: {mesh: {builtin: 'sphere'}}})")
    page.evaluate("() => window.ndfshade.idle()")
    page.evaluate("() => window.ndfshade.startStrokeProbe()")
    start = page.evaluate("() => window.ndfshade.ndfToClient(-0.5, 0.2)")
    end = page.evaluate("() => window.ndfshade.ndfToClient(0.5, -0.2)")
    page.mouse.move(start["x"], start["y"])
    page.mouse.down()
    steps = 20
    for k in range(1, steps + 1):
        page.mouse.move(
            start["x"] + (end["x"] - start["x"]) * k / steps, start["y"] + (end["y"] - start["y"]) * k / steps
        )
        page.wait_for_timeout(30)
    page.mouse.up()
    page.evaluate("() => window.ndfshade.idle()")
    latencies = page.evaluate("() => window.ndfshade.strokeLatencies()")
    page.evaluate("() => window.ndfshade.stopStrokeProbe()")
    latencies.sort()
    return {
        "events": len(latencies),
        "median_frames": latencies[len(latencies) // 2] if latencies else None,
        "max_frames": max(latencies) if latencies else None,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5, help="interleaved measurement rounds (median)")
    parser.add_argument("--frames", type=int, default=3, help="timed frames per measurement (median)")
    parser.add_argument("--json", type=Path, help="also write the results here")
    parser.add_argument("--environment-only", action="store_true", help="only the environment against the PMREM")
    parser.add_argument(
        "--env-rounds",
        type=int,
        default=3,
        help="interleaved rounds of one frame each under the environment (an N = 256 frame takes "
        "tens of seconds in software GL)",
    )
    args = parser.parse_args()
    if not (HERE / "node_modules" / "three" / "build" / "three.module.js").exists():
        raise SystemExit("three.js is missing: npm install --prefix tests/bench_browser")
    with tempfile.TemporaryDirectory() as scratch:
        live = start_server(Path(scratch) / "data", workers=1)
        url = live.url + "/"
        try:
            with sync_playwright() as playwright:
                browser = playwright.chromium.launch(executable_path=CHROMIUM, headless=True, args=LAUNCH_FLAGS)
                results, latency = (
                    ({}, None) if args.environment_only else frame_times(browser, url, args.rounds, args.frames)
                )
                env_results = environment_frame_times(browser, url, args.env_rounds, 1)
                version = browser.version
                browser.close()
        finally:
            live.stop()
    print(
        f"Chromium {version}, {WIDTH}×{HEIGHT}, median over {args.rounds} interleaved rounds of "
        f"{args.frames} waited-for frames"
    )
    if results:
        print("ratio = editor frame / three.js MeshStandardMaterial frame")
        print(f"{'mesh':7} {'vertices':>8} {'three.js':>9}  {'NDF':18} " + " ".join(f"{t:>16}" for t in TIERS))
    for mesh, row in results.items():
        for label in NDFS:
            cells = " ".join(
                f"{row[f'{label}/{t}']:7.1f} ms {row[f'{label}/{t}'] / row['three.js']:4.2f}×" for t in TIERS
            )
            print(f"{mesh:7} {row['vertices']:>8} {row['three.js']:6.1f} ms  {label:18} {cells}")
    if latency:
        print(
            f"paint stroke → updated frame: median {latency['median_frames']} frame(s), "
            f"max {latency['max_frames']} over {latency['events']} pointer events"
        )
    print(
        f"environment '{ENV_BUILTIN}' + the directional light, sphere, isotropic GGX α = {ENV_ALPHA} "
        f"(three.js roughness {ENV_ALPHA**0.5:.3f}); "
        f"ratio = editor {ENV_TIER} tier frame / three.js MeshPhysicalMaterial + PMREM frame "
        f"(PMREM built once in {env_results['pmrem_build_ms']:.0f} ms)"
    )
    print(f"median over {args.env_rounds} interleaved rounds of 1 waited-for frame")
    print(f"{'N':>5} {'editor':>10} {'three.js':>10} {'ratio':>7}")
    three_ms, lights_ms = env_results["three.js"], env_results["lights only"]
    for n in ENV_SAMPLES:
        print(f"{n:>5} {env_results[str(n)]:7.1f} ms {three_ms:7.1f} ms {env_results[str(n)] / three_ms:6.2f}×")
    prefiltered = env_results["prefiltered"]
    print(
        f"prefiltered {prefiltered:7.1f} ms: {prefiltered / three_ms:.2f}× three.js, "
        f"{prefiltered / lights_ms:.2f}× the lights-only frame ({lights_ms:.1f} ms); "
        f"its build after a stroke {env_results['build']:.0f} ms in the worker (lobes, tangents, table) "
        f"+ {env_results['build_gpu']:.0f} ms of M's GPU passes"
    )
    if args.json:
        args.json.write_text(
            json.dumps(
                {
                    "frame_ms": results,
                    "stroke_latency": latency,
                    "environment_frame_ms": env_results,
                    "width": WIDTH,
                    "height": HEIGHT,
                    "chromium": version,
                },
                indent=1,
            )
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())

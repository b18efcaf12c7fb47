"""A mouse that does not wait for the page, as a real one does not: moves sent at a fixed rate
through Playwright's async API, each without waiting for the page to take the last (the sync
API's `mouse.move` waits, so a slow page would slow the hand down and no moves would pile up).
It runs in a thread of its own with its own Chromium, beside the suite's sync browser."""

from __future__ import annotations

import asyncio
import threading

from .pages import CHROMIUM, LAUNCH_FLAGS

# Composite the page on the (software) GPU too, as a browser with a GPU does. With the suite's
# --disable-gpu the compositor is software and Chromium reads every WebGL frame back to present
# it, blocking the page's main thread for the whole frame whatever the page does.
GPU_COMPOSITING_FLAGS = [flag for flag in LAUNCH_FLAGS if flag != "--disable-gpu"] + [
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
]


async def drag(page, points, interval_s: float, before_release=None) -> None:
    """Press at points[0], move through the rest one every `interval_s` without waiting, release
    (after `await before_release()` when given, the button still held)."""
    await page.mouse.move(*points[0])
    await page.mouse.down()
    moves = []
    for point in points[1:]:
        moves.append(asyncio.create_task(page.mouse.move(*point)))
        await asyncio.sleep(interval_s)
    await asyncio.gather(*moves)
    if before_release:
        await before_release()
    await page.mouse.up()


def run_page(url: str, viewport: dict, script, flags=GPU_COMPOSITING_FLAGS):
    """Open `url` in a fresh Chromium page, wait for the editor, return `await script(page)` (in a thread)."""
    from playwright.async_api import async_playwright

    async def main():
        async with async_playwright() as playwright:
            browser = await playwright.chromium.launch(executable_path=CHROMIUM, headless=True, args=flags)
            try:
                page = await (await browser.new_context(viewport=viewport)).new_page()
                await page.goto(url)
                await page.wait_for_function("() => !!window.ndfshade", timeout=30000)
                await page.evaluate("() => window.ndfshade.idle()")
                return await script(page)
            finally:
                await browser.close()

    outcome = {}

    def thread():
        try:
            outcome["value"] = asyncio.run(main())
        except BaseException as error:  # handed to the test's thread
            outcome["error"] = error

    worker = threading.Thread(target=thread)
    worker.start()
    worker.join()
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"]

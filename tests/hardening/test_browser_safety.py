"""Browser safety over HTTP: a strict Content-Security-Policy everywhere, user text escaped in /m/{id}.

The Playwright check that no dialog opens belongs to the browser tests; here the served
bytes are checked: the raw markup of a hostile material name never appears in the page.
"""

from __future__ import annotations

import html
import re

import pytest
from live_server import LiveServer

from .live import material_json

RAW_MARKUP = ("<img src=x", "<script>alert", "<svg onload")
HOSTILE_NAMES = ["<img src=x onerror=alert(1)>", '"><script>alert(1)</script>', "</script><svg onload=alert(1)>"]


@pytest.fixture(scope="module")
def stored(live_server: LiveServer) -> dict[str, str]:
    """Hostile name → id of a stored material carrying it."""
    ids = {}
    with live_server.new_client() as client:
        for index, name in enumerate(HOSTILE_NAMES):
            response = client.post("/api/materials", json=material_json(name=name, kd=(0.1 * index, 0.2, 0.2)))
            assert response.status_code == 201, response.text
            ids[name] = response.json()["id"]
    return ids


def directives(header: str) -> dict[str, list[str]]:
    return {part.split()[0]: part.split()[1:] for part in header.split(";") if part.strip()}


@pytest.mark.parametrize(
    "path",
    [
        "/",
        "/m/{id}",
        "/api/materials/{id}",
        "/api/materials/{id}/ndf.png",
        "/healthz",
        "/api/limits",
        "/openapi.json",
        "/api/materials/" + "0" * 32,
        "/api/materials/not-an-id",
    ],
)
def test_csp_on_every_answer(live_server: LiveServer, stored: dict[str, str], path: str) -> None:
    with live_server.new_client() as client:
        response = client.get(path.format(id=stored[HOSTILE_NAMES[0]]))
    policy = directives(response.headers["content-security-policy"])
    assert policy["script-src"] == ["'self'"], policy
    assert policy["object-src"] == ["'none'"]
    assert policy["frame-ancestors"] == ["'none'"]
    assert "'unsafe-inline'" not in policy.get("default-src", []) + policy.get("style-src", [])
    assert response.headers["x-content-type-options"] == "nosniff"


@pytest.mark.parametrize("name", HOSTILE_NAMES)
def test_hostile_name_is_escaped_in_share_page(live_server: LiveServer, stored: dict[str, str], name: str) -> None:
    with live_server.new_client() as client:
        page = client.get(f"/m/{stored[name]}")
    assert page.status_code == 200
    assert page.headers["content-type"].startswith("text/html")
    text = page.text
    assert name not in text
    assert not [marker for marker in RAW_MARKUP if marker in text.lower()]
    assert html.escape(name) in text  # e.g. in og:title and <title>
    executable = [
        attrs
        for attrs in re.findall(r"<script([^>]*)>", text, re.IGNORECASE)
        if 'type="application/json"' not in attrs and "src=" not in attrs
    ]
    assert not executable, "inline scripts would be blocked by the CSP and must not exist"


@pytest.mark.browser
def test_share_page_of_hostile_name_opens_no_dialog(live_server: LiveServer, stored: dict[str, str], browser) -> None:
    """Chromium opens /m/{id} for each hostile name: no dialog, no CSP violation, the name shows as text."""
    dialogs: list[str] = []
    for name, material_id in stored.items():
        page = browser.new_page()  # a context of its own
        violations: list[str] = []
        page.on("dialog", lambda dialog: (dialogs.append(dialog.message), dialog.dismiss()))
        page.on(
            "console", lambda message: "Content Security Policy" in message.text and violations.append(message.text)
        )
        try:
            page.goto(f"{live_server.url}/m/{material_id}")
            page.wait_for_function("() => !!window.ndfshade", timeout=30000)
            page.wait_for_timeout(300)
            assert name in page.title()
            assert page.locator("img[src=x]").count() == 0 and page.locator("svg[onload]").count() == 0
            assert not violations, violations
        finally:
            page.context.close()
    assert dialogs == []

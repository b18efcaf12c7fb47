"""The example pages under /examples/: static/examples/three.html, the three.js example of
static/js/three/ndf-material.js. Its import map (which resolves the peer import "three" to the
npm package served under /vendor/three) is inline, so the page's CSP allows exactly that
script by its SHA-256 and nothing else inline."""

from __future__ import annotations

import base64
import hashlib
import re
from pathlib import Path

from ..http.middleware import CSP

_IMPORT_MAP = re.compile(r'<script type="importmap">(.*?)</script>', re.S)


def three_example(static_dir: Path) -> tuple[str, str] | None:
    """The page's HTML and its Content-Security-Policy, or None when the page is not installed."""
    try:
        text = (static_dir / "examples" / "three.html").read_text(encoding="utf-8")
    except FileNotFoundError:
        return None
    digest = "".join(
        f" 'sha256-{base64.b64encode(hashlib.sha256(m.encode()).digest()).decode()}'" for m in _IMPORT_MAP.findall(text)
    )
    return text, CSP.replace("script-src 'self'", "script-src 'self'" + digest, 1)

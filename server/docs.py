"""The Swagger UI page at /docs with a CSP that admits exactly its CDN assets and its inline script."""

from __future__ import annotations

import base64
import hashlib
import re

from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import HTMLResponse

SWAGGER_CDN = "https://cdn.jsdelivr.net"
FAVICON_HOST = "https://fastapi.tiangolo.com"


def docs_response(openapi_url: str = "/openapi.json") -> HTMLResponse:
    """Swagger UI, its one inline script allowed by hash (no 'unsafe-inline')."""
    page = get_swagger_ui_html(openapi_url=openapi_url, title="ndfshade API")
    scripts = re.findall(rb"<script>(.*?)</script>", page.body, re.DOTALL)
    hashes = " ".join(f"'sha256-{base64.b64encode(hashlib.sha256(s).digest()).decode()}'" for s in scripts)
    csp = (f"default-src 'self'; script-src 'self' {SWAGGER_CDN} {hashes}; style-src 'self' {SWAGGER_CDN}; "
           f"img-src 'self' data: {FAVICON_HOST}; connect-src 'self'; object-src 'none'; base-uri 'none'; "
           "frame-ancestors 'none'")
    return HTMLResponse(page.body, headers={"content-security-policy": csp})

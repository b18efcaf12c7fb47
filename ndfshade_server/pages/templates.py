"""The editor page for `/` and `/m/{id}`: static/index.html with share-preview meta tags, the oEmbed
discovery link and the material's lineage injected; the gallery and embed pages with their boot
data; and the plain 404 page of a share link whose material is not stored.

Everything user-supplied (the material name, the request's host) is escaped with
`html.escape`; the boot data the editor reads goes in a ``<script type="application/json">``
block (data, not code, so the CSP allows it) with ``<``, ``>`` and ``&`` escaped as JSON
``\\u`` sequences so no text can close the element.
"""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import Any
from urllib.parse import quote

BOOT_ELEMENT_ID = "ndfshade-boot"
THUMBNAIL_SIZE = 512

_FALLBACK_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>ndfshade</title>
</head>
<body>
<h1>ndfshade</h1>
<p>The editor is not installed in this build (no static/index.html). The API is documented at
<a href="/docs">/docs</a>.</p>
</body>
</html>
"""


_MISSING_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="robots" content="noindex">
<title>Material not found · ndfshade</title>
</head>
<body>
<main>
<h1>This material doesn't exist</h1>
<p>No material with the id <code>{material_id}</code> is stored here: the link may be mistyped, or the
material was never saved on this server.</p>
<p><a href="/">Start a new material</a> in the editor.</p>
</main>
</body>
</html>
"""


def missing_material_page(material_id: str) -> str:
    """The HTML 404 page of a share link `/m/{id}` whose material is not stored."""
    return _MISSING_PAGE.format(material_id=html.escape(material_id))


def load_template(static_dir: Path, name: str = "index.html") -> str:
    """A page of the editor's static folder (index.html, gallery.html, embed.html), or a minimal page
    when the editor is not there."""
    try:
        return (static_dir / name).read_text(encoding="utf-8")
    except FileNotFoundError:
        return _FALLBACK_PAGE


def boot_page(template: str, boot: dict[str, Any], tags: list[str] | None = None) -> str:
    """`template` with `tags` and the boot data block put before </head>."""
    block = (
        "\n".join([*(tags or []), f'<script type="application/json" id="{BOOT_ELEMENT_ID}">{boot_json(boot)}</script>'])
        + "\n"
    )
    marker = template.lower().find("</head>")
    if marker < 0:
        return block + template
    return template[:marker] + block + template[marker:]


def editor_page(
    template: str,
    base_url: str,
    material_id: str | None = None,
    material: dict[str, Any] | None = None,
    lineage: dict[str, Any] | None = None,
) -> str:
    """The page with meta tags and boot data for `material` (or the plain editor when None).

    `lineage` ({"parent": {"id", "name"} or None, "remixes": count}) goes into the boot data, where
    the editor shows the parent's link and the remix count.
    """
    base = base_url.rstrip("/")
    tags: list[str] = []
    boot: dict[str, Any] = {"material_id": material_id, **({"lineage": lineage} if lineage is not None else {})}
    if material_id is not None and material is not None:
        name = str(material.get("name") or "untitled")
        image = f"{base}/api/materials/{material_id}/thumbnail.png?size={THUMBNAIL_SIZE}&mesh=sphere&tier=auto"
        meta = {
            "og:type": "website",
            "og:site_name": "ndfshade",
            "og:title": name,
            "og:description": describe(material),
            "og:image": image,
            "og:image:width": str(THUMBNAIL_SIZE),
            "og:image:height": str(THUMBNAIL_SIZE),
            "og:image:alt": f"{name} on a sphere",
            "og:url": f"{base}/m/{material_id}",
        }
        tags += [f'<meta property="{key}" content="{html.escape(value, quote=True)}">' for key, value in meta.items()]
        tags += [
            '<meta name="twitter:card" content="summary_large_image">',
            f'<meta name="twitter:title" content="{html.escape(name, quote=True)}">',
            f'<meta name="twitter:image" content="{html.escape(image, quote=True)}">',
            f'<meta name="description" content="{html.escape(describe(material), quote=True)}">',
            oembed_link(base, material_id, name),
        ]
    if material is not None:
        template = _retitle(template, f"{material.get('name') or 'untitled'} · ndfshade")
    return boot_page(template, boot, tags)


def oembed_link(base: str, material_id: str, name: str) -> str:
    """The oEmbed discovery tag of a share page (https://oembed.com, §4)."""
    href = f"{base}/oembed?url={quote(f'{base}/m/{material_id}', safe='')}&format=json"
    return (
        f'<link rel="alternate" type="application/json+oembed" href="{html.escape(href, quote=True)}" '
        f'title="{html.escape(name, quote=True)}">'
    )


def describe(material: dict[str, Any]) -> str:
    """A one-line description of a material for link previews (plain text; escape before use)."""
    terms = [term for term in ("shadowing", "fresnel") if material.get(term)]
    ks = ", ".join(f"{c:.3g}" for c in material.get("ks", []))
    return (
        f"A painted-NDF microfacet material (ks {ks}; {' + '.join(terms) or 'no'} terms) "
        f"— open it in the ndfshade editor."
    )


def boot_json(value: Any) -> str:
    """JSON safe inside a <script> element: no '<', '>' or '&' characters at all."""
    text = json.dumps(value, ensure_ascii=True, sort_keys=True)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _retitle(template: str, title: str) -> str:
    lower = template.lower()
    start, end = lower.find("<title>"), lower.find("</title>")
    if start < 0 or end < start:
        return template
    return template[:start] + f"<title>{html.escape(title)}</title>" + template[end + len("</title>") :]

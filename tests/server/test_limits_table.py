"""The limits table the docs show is `ndfshade_server.limits`' docstring (docs/hooks.py): it names
every field of `Limits` and nothing else, so the docs cannot drift from the code."""

from __future__ import annotations

import dataclasses
import re

from ndfshade_server import limits


def test_the_docstring_table_names_every_limit_and_only_them() -> None:
    rows = [line for line in limits.__doc__.splitlines() if line.startswith("| ``")]
    named = {name for row in rows for name in re.findall(r"``(\w+)``", row.split("|")[1])}
    assert named == {field.name for field in dataclasses.fields(limits.Limits)}

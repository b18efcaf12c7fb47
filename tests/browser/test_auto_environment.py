"""The editor's auto tier under an environment: the tier text names the sample count N the server
chose, and the samples menu's `auto` draws with it (README.md, "The auto tier")."""

from __future__ import annotations

import pytest

pytestmark = pytest.mark.browser

DECIDED_WITH_N = """() => { const a = window.ndfshade.autoTier();
    return a.choice !== null && a.choice.env_samples != null && !a.pending; }"""


def test_auto_names_its_sample_count_and_draws_with_it(editor):
    editor.page.select_option("#environment", "studio")
    editor.page.select_option("#env-samples", "auto")
    editor.page.wait_for_function(DECIDED_WITH_N, timeout=90000)
    editor.idle()
    choice = editor.call("() => window.ndfshade.autoTier()")["choice"]
    n = choice["env_samples"]
    assert n in (4, 16, 64, 256)
    state = editor.state()
    assert state["render"]["envSamples"] == "auto" and state["variant"]["envSamples"] == n
    text = editor.page.text_content("#auto-choice")
    assert text.startswith(f"auto → {choice['tier']}, N = {n}: predicted "), text
    print(f"\neditor default scene in the studio: {text} ({choice['decide_ms']} ms; {choice['reason']})")

"""The editor's auto tier under an environment: the tier text names the sample count N the server
chose, and the samples menu's `auto` draws with it (docs/tiers.md, "The auto tier")."""

from __future__ import annotations

import pytest

pytestmark = pytest.mark.browser

DECIDED_WITH_N = """() => { const a = window.ndfshade.autoTier();
    return a.choice !== null && a.choice.env_samples != null && !a.pending; }"""


def test_auto_names_its_sample_count_and_draws_with_it(editor):
    editor.page.select_option("#environment", "studio")
    editor.page.select_option("#env-method", "sampled")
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


def test_the_tier_line_names_the_n_the_view_draws_with(editor):
    """With a fixed N in the samples menu the view draws that N, whatever auto would choose: the tier
    line and the overlay say the N drawn (and auto's own N beside it where they differ)."""
    editor.page.select_option("#environment", "studio")
    editor.page.select_option("#env-method", "sampled")
    editor.page.select_option("#env-samples", "4")
    editor.page.wait_for_function(DECIDED_WITH_N, timeout=90000)
    editor.idle()
    drawn = editor.state()["variant"]["envSamples"]
    chosen = editor.call("() => window.ndfshade.autoTier()")["choice"]
    text = editor.page.text_content("#auto-choice")
    print(f"\n[tier line] auto chose N = {chosen['env_samples']}; drawn N = {drawn}: {text}")
    assert drawn == 4
    if chosen["env_samples"] == 4:
        assert text.startswith(f"auto → {chosen['tier']}, N = 4: "), text
    else:
        assert text.startswith(f"auto → {chosen['tier']}, drawn with N = 4 (the samples menu): predicted "), text
        assert f"auto's N = {chosen['env_samples']}" in text
    assert "N = 4" in editor.page.text_content("#frame-time")
    editor.page.check('input[name="tier"][value="pixel"]')
    editor.idle()
    assert editor.page.text_content("#auto-choice") == "drawing pixel, environment sampled with N = 4"

"""schemathesis against the live server's /openapi.json: no 5xx, answers conform to the published schema.

Bounded: at most MAX_EXAMPLES generated requests per operation and generation mode (valid
and invalid input), no shrinking (a failure is reported as found), no example database,
no per-example deadline (a first builtin-mesh
pack can take a second on a busy machine). Operations are read from the running server, so
each is fuzzed through schemathesis's Hypothesis strategy inside one test per mode.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterator

import pytest
import schemathesis
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis.errors import Unsatisfiable
from live_server import LiveServer, start_server
from schemathesis.checks import not_a_server_error
from schemathesis.generation import GenerationMode
from schemathesis.schemas import APIOperation
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_headers_conformance,
    response_schema_conformance,
    status_code_conformance,
)

MAX_EXAMPLES = 25
REQUEST_TIMEOUT_S = 30
CHECKS = [
    not_a_server_error,
    status_code_conformance,
    content_type_conformance,
    response_headers_conformance,
    response_schema_conformance,
]
EXAMPLES: Counter[str] = Counter()


@pytest.fixture(scope="module")
def fuzz_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveServer]:
    server = start_server(tmp_path_factory.mktemp("fuzz") / "data", workers=1)
    yield server
    server.stop()


def operations(server: LiveServer) -> list[APIOperation]:
    """Every operation the live server publishes."""
    schema = schemathesis.openapi.from_url(server.url + "/openapi.json")
    return [result.ok() for result in schema.get_all_operations()]


def fuzz(operation: APIOperation, mode: GenerationMode) -> None:
    """Run up to MAX_EXAMPLES generated requests of one operation through every check."""

    @given(case=operation.as_strategy(generation_mode=mode))
    @settings(
        max_examples=MAX_EXAMPLES,
        deadline=None,
        database=None,
        derandomize=True,
        phases=[Phase.explicit, Phase.generate],
        suppress_health_check=list(HealthCheck),
    )
    def run(case: schemathesis.Case) -> None:
        EXAMPLES[f"{operation.label} [{mode.value}]"] += 1
        case.call_and_validate(checks=CHECKS, timeout=REQUEST_TIMEOUT_S)

    run()


@pytest.mark.parametrize("mode", [GenerationMode.POSITIVE, GenerationMode.NEGATIVE], ids=lambda m: m.value)
def test_api_conforms_to_its_schema(fuzz_server: LiveServer, mode: GenerationMode) -> None:
    found = operations(fuzz_server)
    assert len(found) >= 8, [operation.label for operation in found]
    failures = {}
    for operation in found:
        try:
            fuzz(operation, mode)
        except Unsatisfiable:
            if mode is not GenerationMode.NEGATIVE:
                raise
            continue  # an operation without parameters or body has no invalid input to send
        except Exception as exc:  # noqa: BLE001 - collect every operation's failure, then report them all
            failures[operation.label] = f"{type(exc).__name__}: {str(exc)[:1500]}"
    assert not failures, "\n\n".join(f"{label}: {text}" for label, text in failures.items())


def test_examples_were_generated(fuzz_server: LiveServer) -> None:
    """Runs after the fuzzing: examples were sent and the server is still healthy."""
    total = sum(EXAMPLES.values())
    print(f"\nschemathesis: {total} examples over {len(EXAMPLES)} operation × mode pairs")
    assert total >= 100
    with fuzz_server.new_client() as client:
        assert client.get("/healthz").status_code == 200

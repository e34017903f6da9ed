"""What a running ``symbolink serve`` tells through its endpoints, and how the fault tests
break its ontology file (``test_service_faults.py``, ``test_service_restarts.py``)."""

from __future__ import annotations

import hashlib
from pathlib import Path

import httpx
from service_fixtures import BROKEN, save_like_an_editor

#: The smallest translate body; the watch interval [s] the fault tests' servers poll at.
LIFT = {"triples": [["lift", "spatula"]]}
WATCH_INTERVAL = "0.2"


def sha256_hex(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def metric_value(text: str, name: str) -> float:
    """The value of the sample ``name`` (with its labels, exactly) in Prometheus text."""
    for line in text.splitlines():
        if line.startswith(name + " "):
            return float(line.rsplit(" ", 1)[1])
    return 0.0


def executions_run(http: httpx.Client) -> float:
    """Executions run so far, whatever their result."""
    prefix = "symbolink_executions_total{"
    lines = http.get("/metrics").text.splitlines()
    return sum(float(line.rsplit(" ", 1)[1]) for line in lines if line.startswith(prefix))


def failed_reloads(http: httpx.Client, trigger: str) -> float:
    name = f'symbolink_kb_reloads_total{{result="failed",trigger="{trigger}"}}'
    return metric_value(http.get("/metrics").text, name)


def serving_digest(http: httpx.Client) -> str:
    return http.get("/v1/kb").json()["digest"]


def break_file(path: Path, name: str) -> None:
    """Replace ``path`` by the broken file ``BROKEN[name]``: a truncated save written in place
    (caught half way), the others saved as an editor does."""
    data = BROKEN[name]()
    if name == "truncated":
        path.write_bytes(data)
    else:
        save_like_an_editor(path, data)

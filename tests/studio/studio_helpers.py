"""Helpers of the studio's in-process tests (``test_studio_api.py``, ``test_studio_assets.py``)."""

from __future__ import annotations

import os

import pytest
from symbolink.service.routers.studio import static_dir


def require_built() -> None:
    """Skip when the page was never built (``make studio``); under ``CI=true`` fail instead."""
    if (static_dir() / "index.html").is_file():
        return
    reason = f"the studio page is not built ({static_dir()}); run `make studio`"
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(reason)
    pytest.skip(reason)


def problem_of(response, status: int) -> dict:
    assert response.status_code == status, response.text
    assert response.headers["content-type"].startswith("application/problem+json")
    return response.json()

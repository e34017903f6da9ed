"""A small run of ``scripts/fuzz_http.py`` (the script runs 20,000 cases): hypothesis-generated
requests through the whole HTTP stack answer no 5xx, and every error is a problem document."""

from __future__ import annotations


def test_generated_requests_never_answer_5xx(http_fuzz):
    with http_fuzz.make_client() as client:
        result = http_fuzz.run(client, cases=250, seed=1)
    assert result["cases"] >= 250
    assert result["failed"] == 0, result["failures"]
    assert result["server_errors"] == 0
    assert result["statuses"].get("200", 0) > 0  # some cases get through to the work

"""/docs works offline: its page and every asset it names come from the service itself."""

from __future__ import annotations

import re

from starlette.routing import Mount

EXTERNAL = re.compile(r"(?:https?:)?//[A-Za-z0-9.-]+")
LINKS = re.compile(r"""(?:src|href)\s*=\s*["']([^"']+)["']""")


def routes(items):
    """Every route, those of included routers too."""
    for route in items:
        inner = getattr(route, "original_router", None)
        if inner is not None:
            yield from routes(inner.routes)
        elif not isinstance(route, Mount):
            yield route


def html_pages(client) -> dict[str, str]:
    """Every page of the app, GET routes without path parameters, that answers HTML."""
    pages = {}
    found = list(routes(client.app.routes))
    assert len(found) > 10  # the routers' routes are seen
    for route in found:
        if "{" in route.path or "GET" not in (route.methods or ()):
            continue
        response = client.get(route.path)
        if response.headers.get("content-type", "").startswith("text/html"):
            pages[route.path] = response.text
    return pages


def test_no_page_names_an_external_url(client):
    pages = html_pages(client)
    assert "/docs" in pages
    for path, text in pages.items():
        assert EXTERNAL.findall(text) == [], path


def test_every_asset_the_docs_page_names_is_served(client):
    text = client.get("/docs").text
    links = LINKS.findall(text)
    assert len(links) >= 3  # the script, the style sheet, the icon
    for link in links:
        response = client.get(link)
        assert response.status_code == 200, link
        assert len(response.content) > 100, link
    script = client.get("/docs-assets/swagger-ui-bundle.js").text
    assert "SwaggerUIBundle" in script
    assert "'/openapi.json'" in text
    assert '"validatorUrl": null' in text  # no badge fetched from validator.swagger.io


def test_redoc_is_not_served(client):
    """Its bundle fetches a logo from a CDN when it renders: not offline."""
    assert client.get("/redoc").status_code == 404


def test_openapi_names_its_request_examples_and_they_work(client):
    document = client.get("/openapi.json").json()
    translate = document["paths"]["/v1/translate"]["post"]["requestBody"]["content"]
    named = translate["application/json"]["examples"]
    assert {"paper-designator", "triples", "plan"} <= set(named)
    for name, example in named.items():
        answer = client.post("/v1/translate", json=example["value"])
        assert answer.status_code == 200, (name, answer.text)
        assert answer.json()["ignored"] == [], name
    assert len(client.post("/v1/translate", json=named["plan"]["value"]).json()["steps"]) == 4
    check = document["paths"]["/v1/check"]["post"]["requestBody"]["content"]["application/json"]
    for example in check["examples"].values():
        assert client.post("/v1/check", json=example["value"]).status_code == 200
    execute = document["paths"]["/v1/execute"]["post"]["requestBody"]["content"]
    assert "plan" in execute["application/json"]["examples"]


def test_openapi_descriptions_point_at_nothing_a_user_lacks(client):
    """No DESIGN.md, SPEC or equation numbers of a paper the reader may not have."""
    text = client.get("/openapi.json").text
    assert re.findall(r"DESIGN\.md|SPEC|Eq\. ?\d", text) == []

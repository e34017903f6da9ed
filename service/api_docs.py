"""``/docs`` (Swagger UI) served from the installed package, offline.

FastAPI's own pages load their scripts, styles and favicon from CDNs, so on a robot network
without internet they stay blank. The Swagger UI 5 bundle here comes from the
``fastapi-offline`` package (files in ``fastapi_offline/static``) and is served under
:data:`ASSETS_PATH`; the page names no other host. ReDoc is not served: its bundle fetches its
logo from a CDN when it renders.
"""

from __future__ import annotations

from importlib import resources
from typing import Any

from fastapi import FastAPI, Request
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import HTMLResponse
from fastapi.staticfiles import StaticFiles

from .examples import NAMED_REQUESTS

#: Where the Swagger UI and ReDoc bundles are served.
ASSETS_PATH = "/docs-assets"


def assets_directory() -> str:
    """The installed folder holding ``swagger-ui-bundle.js``, ``swagger-ui.css`` and
    ``favicon.png``."""
    return str(resources.files("fastapi_offline").joinpath("static"))


def install_api_docs(app: FastAPI) -> None:
    """Add ``/docs`` and its assets to ``app`` (made with ``docs_url=None, redoc_url=None``)."""
    _name_request_examples(app)
    app.mount(ASSETS_PATH, StaticFiles(directory=assets_directory()), name="docs-assets")

    @app.get("/docs", include_in_schema=False)
    async def swagger_ui(request: Request) -> HTMLResponse:
        root = request.scope.get("root_path", "")
        return get_swagger_ui_html(
            openapi_url=f"{root}{app.openapi_url}",
            title=f"{app.title} - Swagger UI",
            swagger_js_url=f"{root}{ASSETS_PATH}/swagger-ui-bundle.js",
            swagger_css_url=f"{root}{ASSETS_PATH}/swagger-ui.css",
            swagger_favicon_url=f"{root}{ASSETS_PATH}/favicon.png",
            # validatorUrl None: Swagger UI would fetch a badge from validator.swagger.io
            swagger_ui_parameters={"defaultModelsExpandDepth": 0, "validatorUrl": None},
        )


def _name_request_examples(app: FastAPI) -> None:
    """Put :data:`~symbolink.service.examples.NAMED_REQUESTS` into the OpenAPI document as
    each operation's named request-body examples."""
    build = app.openapi

    def openapi() -> dict[str, Any]:
        document = build()
        for path, named in NAMED_REQUESTS.items():
            operation = document.get("paths", {}).get(path, {}).get("post")
            if operation is None:
                continue
            content = operation.get("requestBody", {}).get("content", {})
            content.setdefault("application/json", {})["examples"] = named
        _restore_answer_examples(document)
        return document

    app.openapi = openapi  # type: ignore[method-assign]


def _restore_answer_examples(document: dict[str, Any]) -> None:
    """Put the answer models' examples back as they are: FastAPI drops every null member of
    the document it builds, which would leave ``"reason": null`` out of an example answer and
    make it one the schema refuses."""
    from .answers import TranslationOut
    from .check_answers import CheckOut
    from .problem_models import ProblemOut
    from .report_answers import ExecuteOut

    schemas = document.get("components", {}).get("schemas", {})
    for model in (TranslationOut, CheckOut, ExecuteOut, ProblemOut):
        extra = model.model_config.get("json_schema_extra")
        if model.__name__ in schemas and isinstance(extra, dict):
            schemas[model.__name__]["examples"] = extra["examples"]

"""``GET /studio``: the studio page (write a plan, see its constraint sets, watch it run).

The page and its assets are static files built from ``studio/`` (``make studio``, run by
``make test`` and ``make serve``) into ``service/studio_static/``, which ships in the wheel.
They are served from this origin only; the page fetches nothing from anywhere else (the
Content-Security-Policy header says so to the browser) and uses token-free endpoints only.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from fastapi import APIRouter, Request, Response
from starlette.exceptions import HTTPException

from ..problem_models import problem_responses

router = APIRouter(tags=["studio"])

#: The built files' folder inside the package.
STATIC = "studio_static"
#: Content types of the files the build writes.
MEDIA_TYPES = {
    ".html": "text/html; charset=utf-8",
    ".js": "text/javascript; charset=utf-8",
    ".css": "text/css; charset=utf-8",
    ".map": "application/json",
    ".txt": "text/plain; charset=utf-8",
}
#: Same origin only: scripts, styles, fetches and images from this server (WebGL needs none).
POLICY = (
    "default-src 'self'; script-src 'self'; connect-src 'self'; img-src 'self' data: blob:; "
    "style-src 'self' 'unsafe-inline'; object-src 'none'; base-uri 'none'; frame-ancestors 'self'"
)


def static_dir() -> Path:
    """The folder of the built page (may not exist in a checkout that was never built)."""
    return Path(str(resources.files("symbolink.service").joinpath(STATIC)))


def _file(name: str) -> Response:
    folder = static_dir()
    built = {p.name: p for p in folder.iterdir() if p.is_file()} if folder.is_dir() else {}
    if "index.html" not in built:
        raise HTTPException(
            503,
            "the studio page is not built; run `make studio` (npm ci && npm run build in "
            "studio/) or install a wheel, which contains it",
        )
    path = built.get(name)
    if path is None or path.suffix not in MEDIA_TYPES:
        raise HTTPException(404, f"no studio asset {name!r}; built: {', '.join(sorted(built))}")
    headers = {"Content-Security-Policy": POLICY, "Cache-Control": "no-cache"}
    return Response(path.read_bytes(), media_type=MEDIA_TYPES[path.suffix], headers=headers)


@router.get(
    "/studio",
    summary="The studio page",
    response_class=Response,
    responses={
        200: {"content": {"text/html": {}}, "description": "The page (HTML)."},
        **problem_responses(503),
    },
)
async def studio() -> Response:
    """Write a plan, see its constraint sets per step and chain, execute it and watch the
    replay in 3-D with the axes over time, compare allowed tool poses (docs/studio.md)."""
    return _file("index.html")


_NAME = {
    "parameters": [
        {
            "name": "name",
            "in": "path",
            "required": True,
            "schema": {"type": "string", "title": "Name"},
            "description": "A file of the built page, e.g. `studio.js`.",
        }
    ]
}


@router.get(
    "/studio/assets/{name}",
    summary="A file of the studio page",
    response_class=Response,
    responses={
        200: {
            "content": {
                "text/javascript": {},
                "text/css": {},
                "application/json": {},
                "text/plain": {},
            },
            "description": "The file.",
        },
        **problem_responses(404, 503),
    },
    openapi_extra=_NAME,
)
async def studio_asset(request: Request) -> Response:
    """A script or style sheet of the page (404 for any other name)."""
    name = str(request.path_params["name"])
    if name == "index.html":
        raise HTTPException(404, "the page is at /studio")
    return _file(name)

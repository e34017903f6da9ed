"""The problem types this service reports: slug, title, status and what each means.

Each is served at ``/problems/<slug>`` (``routers/problems.py``); ``problems.py`` answers an
error with the type its handler names.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class ProblemType:
    """One kind of problem this service reports, served at ``/problems/<slug>``."""

    slug: str
    title: str
    status: int
    description: str

    @property
    def uri(self) -> str:
        return f"/problems/{self.slug}"


def _types(*items: ProblemType) -> dict[str, ProblemType]:
    return {item.slug: item for item in items}


PROBLEM_TYPES: dict[str, ProblemType] = _types(
    ProblemType(
        "malformed-body",
        "malformed request body",
        400,
        "The body is not valid UTF-8 JSON (or uses NaN/Infinity, which JSON does not have). "
        "The problem says where: byte offset, or line and column.",
    ),
    ProblemType(
        "body-too-large",
        "request body too large",
        413,
        "The body exceeds the configured limit (SYMBOLINK_MAX_BODY_BYTES); nothing was parsed.",
    ),
    ProblemType(
        "unsupported-media-type",
        "unsupported media type",
        415,
        "Send the body as application/json (UTF-8).",
    ),
    ProblemType(
        "invalid-request",
        "invalid request",
        422,
        "The JSON does not match the request schema; `errors` lists each location and why.",
    ),
    ProblemType(
        "syntax-error",
        "syntax error",
        422,
        "The designator, triple or plan text cannot be read; `line`, `column`, `line_text` and "
        "`expected` say where and what would have been valid.",
    ),
    ProblemType(
        "invalid-expression",
        "invalid offset expression",
        422,
        "An offset expression cannot be parsed or evaluated.",
    ),
    ProblemType(
        "unknown-name",
        "unknown name",
        422,
        "A name (step, object, frame, ...) is not known; `known` lists the valid ones and "
        "`suggestions` the close ones.",
    ),
    ProblemType(
        "invalid-constraint",
        "invalid constraint",
        422,
        "Numbers that cannot describe a linkage constraint (range with lo > hi, bad weights).",
    ),
    ProblemType(
        "ontology-error",
        "ontology error",
        422,
        "The ontology cannot be loaded, or the reasoner found it inconsistent.",
    ),
    ProblemType(
        "ontology-rejected",
        "ontology rejected",
        422,
        "A reload was refused because the new ontology is unreadable or inconsistent; the "
        "previous knowledge base keeps serving (`serving_digest`).",
    ),
    ProblemType(
        "invalid-scene", "invalid scene", 422, "The scene JSON is invalid; the detail says where."
    ),
    ProblemType(
        "invalid-robot", "invalid robot model", 422, "The robot model cannot be loaded or queried."
    ),
    ProblemType(
        "robot-not-allowed",
        "robot not allowed",
        422,
        "Robots are read only from the configured folder (SYMBOLINK_ROBOTS_DIR); `known` lists "
        "the URDF files there.",
    ),
    ProblemType(
        "controller-error",
        "controller error",
        422,
        "The controller cannot execute what was asked (incompatible step, bad options).",
    ),
    ProblemType(
        "limit-exceeded",
        "request exceeds a limit",
        422,
        "The request asks for more work than allowed (instructions, steps, members, simulated "
        "time, samples, answer size); `limit` and `requested` give the numbers, `setting` the "
        "environment variable that sets the limit.",
    ),
    ProblemType(
        "service-busy",
        "service busy",
        429,
        "Every worker is busy and the queue of waiting requests is full (SYMBOLINK_MAX_QUEUED "
        "and SYMBOLINK_MAX_QUEUED_EXECUTIONS); retry after `Retry-After` seconds.",
    ),
    ProblemType(
        "execution-timeout",
        "execution timed out",
        422,
        "An execution or rank test ran longer than SYMBOLINK_EXECUTION_WALL_TIMEOUT [s] of wall "
        "time and was stopped; `completed_steps` and `steps` say how far it got.",
    ),
    ProblemType(
        "client-closed-request",
        "client closed request",
        499,
        "The client hung up before the answer was ready; its execution was stopped. Only the "
        "server's log and metrics see this.",
    ),
    ProblemType(
        "reload-disabled",
        "reload disabled",
        403,
        "No reload token is configured (SYMBOLINK_RELOAD_TOKEN), so POST /v1/kb/reload is off.",
    ),
    ProblemType(
        "missing-credentials",
        "missing credentials",
        401,
        "Send `Authorization: Bearer <token>`.",
    ),
    ProblemType(
        "invalid-credentials", "invalid credentials", 403, "The bearer token is not the right one."
    ),
    ProblemType(
        "kb-not-ready",
        "knowledge base not ready",
        503,
        "The knowledge base is still loading, or its first load failed (see /readyz).",
    ),
    ProblemType(
        "symbolink-error", "request refused", 422, "The request was refused; see the detail."
    ),
    ProblemType(
        "internal-error",
        "internal server error",
        500,
        "A bug: the request could not be answered. The server log has the details.",
    ),
)

"""Errors the service itself raises; each knows its HTTP status and problem type."""

from __future__ import annotations

from symbolink.core import SymbolinkError


class ServiceError(SymbolinkError):
    """A request the service refuses for a reason of its own (limits, auth, readiness).

    ``status`` is the HTTP status; ``slug`` names the problem type (``/problems/<slug>``).
    """

    title = "request refused"
    status = 422
    slug = "request-refused"
    headers: dict[str, str] = {}  # noqa: RUF012 - read-only class default


class KnowledgeNotReady(ServiceError):
    """The knowledge base has not been loaded (yet, or its first load failed)."""

    title = "knowledge base not ready"
    status = 503
    slug = "kb-not-ready"
    headers = {"Retry-After": "1"}  # noqa: RUF012


class LimitExceeded(ServiceError):
    """A request asks for more work than the settings allow (steps, simulated time, samples).

    ``setting`` (a details member) names the environment variable that sets the limit.
    """

    title = "request exceeds a limit"
    status = 422
    slug = "limit-exceeded"


def over_limit(
    what: str, requested: float, limit: float, setting: str, unit: str = "", hint: str = ""
) -> None:
    """Raise :class:`LimitExceeded` when ``requested`` > ``limit``; ``setting`` is the field of
    :class:`~symbolink.service.settings.Settings` (named as its environment variable)."""
    if requested <= limit:
        return
    variable = "SYMBOLINK_" + setting.upper()
    raise LimitExceeded(
        f"{what}: {requested}{unit} exceeds the limit of {limit}{unit} (set by {variable})"
        + (f"; {hint}" if hint else ""),
        limit=limit,
        requested=requested,
        what=what,
        setting=variable,
    )


class ServiceBusy(ServiceError):
    """Every worker is busy and the queue of waiting requests is full: try again later."""

    title = "service busy"
    status = 429
    slug = "service-busy"
    headers = {"Retry-After": "1"}  # noqa: RUF012


class ExecutionTimedOut(ServiceError):
    """An execution or rank test ran longer (wall-clock time) than the server allows."""

    title = "execution timed out"
    status = 422
    slug = "execution-timeout"


class ReloadDisabled(ServiceError):
    """``POST /v1/kb/reload`` is off because no reload token is configured."""

    title = "reload disabled"
    status = 403
    slug = "reload-disabled"


class MissingCredentials(ServiceError):
    """No ``Authorization: Bearer <token>`` header was sent."""

    title = "missing credentials"
    status = 401
    slug = "missing-credentials"
    headers = {"WWW-Authenticate": 'Bearer realm="symbolink"'}  # noqa: RUF012


class InvalidCredentials(ServiceError):
    """The bearer token does not match the configured one."""

    title = "invalid credentials"
    status = 403
    slug = "invalid-credentials"


class OntologyRejected(ServiceError):
    """A reload failed: the new ontology is unreadable or inconsistent; the old one serves on."""

    title = "ontology rejected"
    status = 422
    slug = "ontology-rejected"


class RobotNotAllowed(ServiceError):
    """A robot path that is not a file inside the configured robots folder."""

    title = "robot not allowed"
    status = 422
    slug = "robot-not-allowed"

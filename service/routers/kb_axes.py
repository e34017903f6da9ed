"""``GET /v1/kb/axes``: the virtual-linkage axes as the serving ontology describes them.

Read by the studio page to say which sizes made a ``<``/``>`` bound (an axis' ``extent``).
"""

from __future__ import annotations

import inspect
from typing import Any

from fastapi import APIRouter, Request, Response

from ..services import ServicesDep
from ..view_models import AxisOut
from .kb import LISTING_RESPONSES, _cached_listing

router = APIRouter(prefix="/v1/kb", tags=["knowledge base"])


def axes_wire(kb: Any) -> list[Any]:
    return [AxisOut.wire_of(a) for a in sorted(kb.axes.values(), key=lambda a: (a.index, a.name))]


@router.get("/axes", response_model=list[AxisOut], responses=LISTING_RESPONSES)
async def axes(request: Request, services: ServicesDep) -> Response:
    """Each axis: index in the chain, unit, linkages, the size property (`extent`) that `<` and
    `>` rules add on it, its counterparts on other linkages, its ontology classes."""
    answer = _cached_listing(request, services, "kb/axes", axes_wire)
    return await answer if inspect.isawaitable(answer) else answer  # async in the hardened service

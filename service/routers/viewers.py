"""The read-only routers the studio page uses (docs/studio.md), registered by ``create_app``."""

from __future__ import annotations

from . import instances, kb_axes, scene, studio

#: Their APIRouters, in the order they are included.
VIEWER_ROUTERS = tuple(m.router for m in (kb_axes, scene, instances, studio))

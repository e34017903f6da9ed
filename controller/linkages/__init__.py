"""One kernel per virtual linkage kind (:class:`symbolink.core.Linkage`), looked up by
:func:`kernel`; a kind without a kernel is an error where it is used, never a silent default.
Adding a kind = one enum member (core), one module here, and the ontology's axis individuals."""

from __future__ import annotations

from symbolink.core import Linkage

from ..angles import ControllerInputError
from . import cartesian, cylindrical, spherical
from .base import COS_ROLL_EPSILON, DISTANCE_EPSILON, LinkageKernel

#: The registered kernels, by linkage kind.
KERNELS: dict[Linkage, LinkageKernel] = {
    module.KERNEL.linkage: module.KERNEL for module in (cylindrical, cartesian, spherical)
}


def kernel(linkage: Linkage | str) -> LinkageKernel:
    """The kernel of ``linkage``; an unknown kind or one without a kernel is an error naming
    the kinds that have one."""
    try:
        kind = Linkage(linkage)
    except ValueError:
        kind = None
    found = KERNELS.get(kind) if kind is not None else None
    if found is None:
        raise ControllerInputError(
            f"no kernel for linkage {str(linkage)!r}; kernels: "
            + ", ".join(k.value for k in KERNELS),
            argument="linkage",
        )
    return found


__all__ = ["COS_ROLL_EPSILON", "DISTANCE_EPSILON", "KERNELS", "LinkageKernel", "kernel"]

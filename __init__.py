"""symbolink: symbolic action designators to constraint sets on a virtual linkage."""

__version__ = "0.1.0"

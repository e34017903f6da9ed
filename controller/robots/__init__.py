"""Robot models shipped with symbolink (URDF)."""

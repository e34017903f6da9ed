"""Example plans, bundled with the package (the pancake task of SPEC §8)."""

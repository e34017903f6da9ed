"""Scenes shipped with symbolink (JSON, docs/scene.md)."""

"""Bundled ``usv-scenario/1`` files (package data); list them with ``usv-cas scenarios``."""

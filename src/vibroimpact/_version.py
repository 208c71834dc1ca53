"""The package version, in one place (read by pyproject.toml, the CLI and every provenance)."""

__version__ = "0.5.0"

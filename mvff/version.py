"""The version of mvff (a module of its own, so that any layer may name it without loading the package's API)."""

__version__ = "0.1.0"

__all__ = ["__version__"]

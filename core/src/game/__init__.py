"""GAME: Generational Adversarial MAP-Elites."""

__version__ = "0.1.0"

from .hookspecs import hookimpl  # noqa: E402

__all__ = ["hookimpl", "__version__"]

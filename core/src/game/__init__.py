"""GAME: Generational Adversarial MAP-Elites."""

__version__ = "0.1.0"

from .hookspecs import hookimpl  # noqa: E402
from .options import Option  # noqa: E402

__all__ = ["Option", "hookimpl", "__version__"]

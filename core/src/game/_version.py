"""The version of game-core (one place; the distribution and the run store read it)."""

__version__ = "0.1.0"

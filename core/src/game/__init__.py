"""GAME: Generational Adversarial MAP-Elites."""

__version__ = "0.1.0"


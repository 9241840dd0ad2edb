"""The options a component declares: a default and the values it accepts (a leaf module).

A plugin registers a component with ``options={"fields": Option(5, min=2, max=1000)}``; a
plain default (``{"fields": 5}``) still works and is the same as ``Option(5)``. The type of
the default is the option's type (an int is accepted for a float). Every value, whether a
default, a domain's override, a preset, a file or ``--set``, is checked in
:func:`game.config.resolve`, before anything is built or written, and a bad one is refused in
one line naming the key, the bound and the value. A float option refuses ``nan`` and
``inf`` unless it says ``finite=False``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import attrs

from .errors import ConfigError


def _tuple_or_none(value: Any) -> tuple[Any, ...] | None:
    return None if value is None else tuple(value)


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


@attrs.frozen
class Option:
    """One option of a component: its default and the values it accepts.

    Attributes:
        default: the value a run gets when nobody sets one; its type is the option's type.
        min, max: inclusive bounds of a number (``None``: unbounded).
        choices: the only values accepted (e.g. ``("euclidean", "cosine")``).
        finite: refuse ``nan`` and ``inf`` (the default); ``False`` lets them through.
        help: one line for users.
    """

    default: Any
    min: float | None = None
    max: float | None = None
    choices: tuple[Any, ...] | None = attrs.field(default=None, converter=_tuple_or_none)
    finite: bool = True
    help: str = ""

    def __attrs_post_init__(self) -> None:
        if self.min is not None and self.max is not None and self.min > self.max:
            raise ValueError(f"option minimum {self.min} is above its maximum {self.max}")
        if _number(self.default):
            if self.min is not None and self.default < self.min:
                raise ValueError(f"option default {self.default} is below the minimum {self.min}")
            if self.max is not None and self.default > self.max:
                raise ValueError(f"option default {self.default} is above the maximum {self.max}")
        if self.choices is not None and self.default not in self.choices:
            raise ValueError(f"option default {self.default!r} is not one of its choices")

    @property
    def default_text(self) -> str:
        """The default as a user writes it in ``--set`` or TOML: ``true``, ``20000``, ``so``."""
        return _literal(self.default)

    @property
    def accepts(self) -> str:
        """The values accepted, in words: ``int, 1 to 1000000``, ``one of so, mo``, ``bool``.

        The type is the default's (an int is accepted for a float); what ``help`` says beyond
        this (a registered name, say) is checked elsewhere.
        """
        if self.choices is not None:
            return "one of " + ", ".join(_literal(c) for c in self.choices)
        kind = type(self.default).__name__
        if self.min is not None and self.max is not None:
            kind += f", {_show(self.min)} to {_show(self.max)}"
        elif self.min is not None:
            kind += f", at least {_show(self.min)}"
        elif self.max is not None:
            kind += f", at most {_show(self.max)}"
        if isinstance(self.default, float) and not self.finite:
            kind += ", nan and inf too"
        return kind

    def check(self, key: str, value: Any) -> None:
        """Raise :class:`~game.errors.ConfigError` (one line) when ``value`` is not accepted.

        ``key`` is the name the user gave (``domain.sigma``); types are checked elsewhere.
        """
        if self.choices is not None and value not in self.choices:
            choices = ", ".join(str(c) for c in self.choices)
            raise ConfigError(f"config key {key!r} must be one of {choices}; got {value!r}")
        if not _number(value):
            return
        if isinstance(value, float) and not math.isfinite(value):
            if self.finite:
                raise ConfigError(f"config key {key!r} must be a finite number, got {value}")
            if math.isnan(value):
                return
        if self.min is not None and value < self.min:
            raise ConfigError(f"config key {key!r} must be at least {_show(self.min)}, "
                              f"got {value}")
        if self.max is not None and value > self.max:
            raise ConfigError(f"config key {key!r} must be at most {_show(self.max)}, "
                              f"got {value}")


def _show(bound: float) -> str:
    """``0.0`` as ``0``, ``1.5`` as ``1.5``: bounds read as the user would write them."""
    return str(int(bound)) if float(bound).is_integer() else str(bound)


def _literal(value: Any) -> str:
    """A value as the user writes it in ``--set`` or TOML: ``true``, ``3``, ``so``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def as_option(value: Any) -> Option:
    """``value`` if it is an :class:`Option`, else ``Option(value)`` (a plain default)."""
    return value if isinstance(value, Option) else Option(value)


def specs_of(options: Mapping[str, Any] | None) -> dict[str, Option]:
    """A component's ``options=`` mapping, every entry an :class:`Option`."""
    return {key: as_option(value) for key, value in (options or {}).items()}

"""Helpers every command line of GAME (the core's and the plugins') shares: strict JSON
output and option types that refuse what would silently give a wrong answer.

- :func:`json_text`: the one way a command prints JSON. Output is strict JSON (RFC 8259):
  a non-finite float (NaN, infinity, numpy's too) becomes ``null``, never the ``NaN`` or
  ``Infinity`` that Python's :mod:`json` writes by default and strict parsers refuse.
- :class:`CommandGroup`: the click group class of ``game`` and of every plugin's command
  group: a :class:`~game.errors.GameError` raised by a command ends in one ``Error:`` line
  and its exit code, and so do an ``sqlite3.Error`` or ``OSError`` no command turned into a
  better message, whether the group runs under ``game`` or on its own (tests).
- :class:`FiniteRange`: ``click.FloatRange`` that also refuses ``nan`` (which compares false
  with every bound, so ``FloatRange`` lets it through) and infinities; :data:`SOLUTION_ID`
  and :data:`MAX_INT`: ids and seeds the run store can hold; :func:`known_executor`: the
  ``--executor`` callback.
"""

from __future__ import annotations

import json
import math
import sqlite3
from typing import Any

import click
import numpy as np

from .errors import GameError, PluginError, one_line
from .plugins import registry


class CommandGroup(click.Group):
    """A click group whose commands' user errors end in one ``Error:`` line (see above)."""

    def invoke(self, ctx: click.Context) -> Any:
        """Run the chosen subcommand, turning what a user can cause into one line."""
        try:
            return super().invoke(ctx)
        except GameError as exc:
            click.echo(f"Error: {one_line(exc)}", err=True)
            ctx.exit(exc.exit_code)
        except sqlite3.Error as exc:
            click.echo(f"Error: the run store could not be read or written ({one_line(exc)})",
                       err=True)
            ctx.exit(2)
        except OSError as exc:
            where = f"{exc.filename}: " if exc.filename else ""
            click.echo(f"Error: {where}{exc.strerror or one_line(exc)}", err=True)
            ctx.exit(2)


#: the largest id or seed an option takes (a signed 64-bit integer, as the run store keeps it)
MAX_INT = 2**63 - 1
#: a solution id, as ``type=`` of a click argument or option
SOLUTION_ID = click.IntRange(0, MAX_INT)


def finite(data: Any) -> Any:
    """``data`` with every non-finite float (Python's or numpy's) replaced by None, numpy
    scalars and arrays turned into Python numbers and lists."""
    if isinstance(data, dict):
        return {k: finite(v) for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [finite(v) for v in data]
    if isinstance(data, bool) or data is None or isinstance(data, (str, int)):
        return data
    if isinstance(data, float):
        return data if math.isfinite(data) else None
    if isinstance(data, np.ndarray):
        return finite(data.tolist())
    if isinstance(data, np.generic):
        return finite(data.item())
    return data


def json_text(data: Any, indent: int | None = 2) -> str:
    """``data`` as strict JSON text: non-finite floats are ``null`` (see :func:`finite`)."""
    return json.dumps(finite(data), indent=indent, allow_nan=False)


def known_executor(ctx: click.Context, param: click.Parameter, value: str) -> str:
    """A click callback for ``--executor``: a name no loaded plugin registered is refused
    with one line, before anything is opened or played."""
    try:
        registry().get("executors", value)
    except PluginError as exc:
        raise click.BadParameter(one_line(exc), ctx, param) from None
    return value


class FiniteRange(click.FloatRange):
    """A float in a range (as :class:`click.FloatRange`), and finite: ``nan`` and ``inf``
    are refused with click's one line."""

    name = "float range"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None):
        number = click.FLOAT.convert(value, param, ctx) if not isinstance(value, float) \
            else value
        if not math.isfinite(number):
            self.fail(f"{value!r} is not a finite number.", param, ctx)
        return super().convert(number, param, ctx)

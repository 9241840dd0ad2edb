"""The hooks a GAME plugin implements: one per kind of component.

Each hook receives a ``register`` callable and calls it once per component it brings, as in
``llm`` and ``datasette``. The core validates and names what is registered; see
:mod:`game.plugins` for the signature of ``register`` for every kind.
"""

from __future__ import annotations

import pluggy

hookspec = pluggy.HookspecMarker("game")
#: the marker of a hook implementation: ``@hookimpl`` on a function named after a hook
hookimpl = pluggy.HookimplMarker("game")


@hookspec
def register_search_spaces(register):
    """Register genome encodings: ``register(name, factory, options={}, help="")``."""


@hookspec
def register_variations(register):
    """Register variation operators: ``register(name, factory, options={}, help="")``."""


@hookspec
def register_evaluators(register):
    """Register evaluators (the games): ``register(name, factory, options={}, help="")``."""


@hookspec
def register_renderers(register):
    """Register renderers of duels to RGB frames.

    ``register(name, factory, options={}, help="")``.
    """


@hookspec
def register_descriptors(register):
    """Register behaviour descriptors: ``register(name, factory, options={}, help="")``."""


@hookspec
def register_archives(register):
    """Register multi-task archive strategies: ``register(name, factory, help="")``."""


@hookspec
def register_executors(register):
    """Register evaluation executors: ``register(name, factory, help="")``."""


@hookspec
def register_loggers(register):
    """Register progress loggers (``--log NAME:TARGET``): ``register(name, factory, help="")``."""


@hookspec
def register_studies(register):
    """Register studies (``game study run NAME``): ``register(name, factory, help="")``; the
    factory returns a :class:`game.studies.Study`."""


@hookspec
def register_report_sections(register):
    """Register sections of ``game report``: ``register(name, factory, help="")``; the factory
    is the section (returns None for a run it does not apply to)."""


@hookspec
def register_commands(cli):
    """Add subcommands to the ``game`` click group ``cli``."""


@hookspec
def register_domains(register):
    """Register domains.

    ``register(name, search_space=, variation=, evaluator=, renderer=, descriptors=, ...)``.
    """

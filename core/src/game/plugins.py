"""The plugin manager: entry-point loading, default plugins, and the component registry.

Plugins are found through the entry-point group ``game.plugins`` and loaded lazily, once, on
the first call to :func:`plugin_manager` or :func:`registry`. ``GAME_LOAD_PLUGINS=a,b``
restricts loading to those distributions (or entry-point names); an empty value loads none.
The built-in components (archives, executors, generic descriptors) are an ordinary default
plugin, :mod:`game.builtins`, whose hooks are ``trylast``: when two plugins register a
component of the same kind and name, the first registration wins, so a user's plugin
overrides a built-in.

The ``register`` callable each hook receives:

- ``register_search_spaces``, ``register_variations``, ``register_evaluators``,
  ``register_renderers``, ``register_descriptors``:
  ``register(name, factory, options=None, help="")``; ``options`` maps each option the
  component accepts to its default (the type of the default is the option's type);
- ``register_archives``, ``register_executors``: ``register(name, factory, help="")``;
- ``register_domains``: ``register(name, *, search_space, variation, evaluator,
  renderer=None, descriptors, options=None, config=None, presets=None, help="",
  score=None)``, naming
  registered components; each component receives, as keyword arguments, the ``domain.*``
  options it declared itself; the domain's ``options`` override those defaults for this
  domain (every key must be declared by one of its components); ``config`` the core settings
  it recommends (e.g. a smaller budget), ``presets`` named configurations such as the
  paper's settings.
"""

from __future__ import annotations

import importlib
import os
import re
from collections.abc import Callable, Mapping
from importlib.metadata import entry_points
from typing import Any

import attrs
import pluggy

from . import __version__, hookspecs
from .errors import PluginError, UnknownComponent  # noqa: F401 (re-exported)

ENTRY_POINT_GROUP = "game.plugins"
DEFAULT_PLUGINS = ("game.builtins",)

COMPONENT_KINDS = (
    "search_spaces",
    "variations",
    "evaluators",
    "renderers",
    "descriptors",
    "archives",
    "executors",
)
KINDS = (*COMPONENT_KINDS, "domains")
SINGULAR = {
    "search_spaces": "search space",
    "variations": "variation",
    "evaluators": "evaluator",
    "renderers": "renderer",
    "descriptors": "descriptor",
    "archives": "archive",
    "executors": "executor",
    "domains": "plugin",
}




@attrs.frozen
class Component:
    """A registered component: its factory, its options with defaults, who brought it."""

    kind: str
    name: str
    plugin: str
    factory: Callable[..., Any]
    options: Mapping[str, Any] = attrs.field(factory=dict)
    help: str = ""


@attrs.frozen
class Domain:
    """A registered domain: the components ``--plugin NAME`` uses unless swapped."""

    name: str
    plugin: str
    search_space: str
    variation: str
    evaluator: str
    renderer: str | None
    descriptors: tuple[str, ...]
    options: Mapping[str, Any] = attrs.field(factory=dict)
    config: Mapping[str, Any] = attrs.field(factory=dict)
    presets: Mapping[str, Mapping[str, Any]] = attrs.field(factory=dict)
    help: str = ""
    score: Callable[[float, float], float] | None = None

    def red_score(self, fitness_red: float, fitness_blue: float) -> float:
        """Red's score in [0, 1] for a duel (Blue's is 1 minus it), for Elo and QD-scores.

        The domain's ``score`` when it registered one, else 1 / 0.5 / 0 as Red's fitness is
        above, equal to or below Blue's.
        """
        if self.score is not None:
            return float(self.score(fitness_red, fitness_blue))
        return 1.0 if fitness_red > fitness_blue else 0.5 if fitness_red == fitness_blue else 0.0


@attrs.frozen
class PluginInfo:
    """What ``game plugins`` prints for one plugin."""

    name: str
    distribution: str
    version: str
    components: Mapping[str, list[str]]


def _normalise(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


_pm: pluggy.PluginManager | None = None
_dists: dict[str, tuple[str, str]] = {}
_registry: Registry | None = None


def plugin_manager() -> pluggy.PluginManager:
    """The process-wide plugin manager, loading plugins on first use."""
    global _pm
    if _pm is not None:
        return _pm
    pm = pluggy.PluginManager("game")
    pm.add_hookspecs(hookspecs)
    allowed = os.environ.get("GAME_LOAD_PLUGINS")
    wanted = None if allowed is None else {_normalise(n) for n in allowed.split(",") if n.strip()}
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        dist = ep.dist.name if ep.dist is not None else ep.name
        version = ep.dist.version if ep.dist is not None else ""
        if wanted is not None and not {_normalise(dist), _normalise(ep.name)} & wanted:
            continue
        try:
            module = ep.load()
        except Exception as exc:  # a broken plugin must not hide behind a traceback
            raise PluginError(f"plugin {ep.name!r} ({dist}) failed to load: {exc}") from exc
        pm.register(module, name=ep.name)
        _dists[ep.name] = (dist, version)
    for name in DEFAULT_PLUGINS:
        pm.register(importlib.import_module(name), name=name)
        _dists[name] = ("game-core", __version__)
    try:
        pm.check_pending()
    except pluggy.PluginValidationError as exc:
        raise PluginError(f"a plugin implements an unknown hook: {exc}") from exc
    _pm = pm
    return pm


def register_plugin(plugin: object, name: str, distribution: str = "", version: str = "") -> None:
    """Register a plugin object by hand (tests, notebooks); the registry is rebuilt."""
    global _registry
    pm = plugin_manager()
    pm.register(plugin, name=name)
    pm.check_pending()
    _dists[name] = (distribution or name, version)
    _registry = None


def unregister_plugin(name: str) -> None:
    """Remove a plugin registered with :func:`register_plugin`."""
    global _registry
    pm = plugin_manager()
    plugin = pm.get_plugin(name)
    if plugin is not None:
        pm.unregister(plugin)
    _dists.pop(name, None)
    _registry = None


def reset() -> None:
    """Forget the plugin manager; the next use loads plugins again (tests change env vars)."""
    global _pm, _registry
    _pm = None
    _registry = None
    _dists.clear()


class Registry:
    """Every component of every loaded plugin, by kind and name."""

    def __init__(self, pm: pluggy.PluginManager):
        self.components: dict[str, dict[str, Any]] = {kind: {} for kind in KINDS}
        self.plugins: list[PluginInfo] = []
        by_plugin: dict[str, dict[str, list[str]]] = {}
        for kind in KINDS:
            caller = getattr(pm.hook, f"register_{kind}")
            # pluggy calls implementations in reverse registration order, trylast ones last.
            for impl in reversed(caller.get_hookimpls()):
                plugin_name = impl.plugin_name
                registered = by_plugin.setdefault(plugin_name, {})
                impl.function(register=self._registrar(kind, plugin_name, registered))
        for plugin_name in pm.list_name_plugin():
            name = plugin_name[0]
            dist, version = _dists.get(name, (name, ""))
            comps = {k: v for k, v in by_plugin.get(name, {}).items() if v}
            self.plugins.append(PluginInfo(name, dist, version, comps))
        self.plugins.sort(key=lambda p: (p.distribution == "game-core", p.name))

    def _registrar(self, kind: str, plugin: str, registered: dict[str, list[str]]):
        table = self.components[kind]

        def register(name: str, *args: Any, **kwargs: Any) -> None:
            if not isinstance(name, str) or not name:
                raise PluginError(f"plugin {plugin!r} registered a {SINGULAR[kind]} without a name")
            if kind == "domains":
                item = Domain(name, plugin, *args, **_tuple_descriptors(kwargs))
            else:
                item = _component(kind, name, plugin, *args, **kwargs)
            if name in table:  # the first registration wins: user plugins before built-ins
                return
            table[name] = item
            registered.setdefault(kind, []).append(name)

        return register

    def names(self, kind: str) -> list[str]:
        """Sorted names of the components of ``kind``."""
        return sorted(self.components[kind])

    def label(self, kind: str, name: str) -> str:
        """How a one-line error names a component: ``evaluator 'blotto' (game-blotto)``, the
        component and the distribution that registered it."""
        item = self.components.get(kind, {}).get(name)
        if item is None:
            return f"{SINGULAR[kind]} {name!r}"
        dist = next((p.distribution for p in self.plugins if p.name == item.plugin), item.plugin)
        return f"{SINGULAR[kind]} {name!r} ({dist})"

    def get(self, kind: str, name: str) -> Any:
        """The component (or domain) ``name`` of ``kind``; one-line error listing choices."""
        try:
            return self.components[kind][name]
        except KeyError:
            choices = ", ".join(self.names(kind)) or "none installed"
            raise UnknownComponent(
                f"unknown {SINGULAR[kind]} {name!r}; choose from: {choices}"
            ) from None


def _tuple_descriptors(kwargs: dict[str, Any]) -> dict[str, Any]:
    kwargs = dict(kwargs)
    kwargs["descriptors"] = tuple(kwargs.get("descriptors", ()))
    kwargs.setdefault("renderer", None)
    for key in ("options", "config", "presets"):
        if kwargs.get(key) is None:
            kwargs[key] = {}
    return kwargs


def _component(
    kind: str,
    name: str,
    plugin: str,
    factory: Callable[..., Any],
    options: Mapping[str, Any] | None = None,
    help: str = "",
) -> Component:
    if not callable(factory):
        raise PluginError(
            f"plugin {plugin!r} registered {SINGULAR[kind]} {name!r} without a factory"
        )
    return Component(kind, name, plugin, factory, dict(options or {}), help)


def registry() -> Registry:
    """The registry of all loaded plugins' components (built once, rebuilt after changes)."""
    global _registry
    if _registry is None:
        _registry = Registry(plugin_manager())
    return _registry

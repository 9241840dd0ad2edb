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
  component accepts to its default (the type of the default is the option's type), or to a
  :class:`game.Option` that gives the default with the values accepted
  (``Option(5, min=2, max=1000)``, ``Option("trade", choices=("trade", "random"))``);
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
import sys
from collections.abc import Callable, Mapping
from importlib.metadata import entry_points
from typing import Any

import attrs
import pluggy

from . import __version__, hookspecs
from .errors import PluginError, UnknownComponent, one_line  # noqa: F401 (re-exported)
from .options import Option, specs_of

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
    #: each option as an :class:`~game.options.Option` (bounds, choices); ``options`` holds
    #: the defaults alone, what the factory receives
    specs: Mapping[str, Option] = attrs.field(factory=dict)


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
_warned: set[str] = set()  # warning lines already printed by this process

#: set (to 1) to make a broken plugin an error instead of a warning (plugin development)
STRICT_ENV = "GAME_STRICT_PLUGINS"


def strict_plugins() -> bool:
    """Whether ``GAME_STRICT_PLUGINS`` asks for a broken plugin to be an error (plugin
    development) instead of a warning and a skipped plugin."""
    return os.environ.get(STRICT_ENV, "").strip().lower() not in ("", "0", "false", "no", "off")


def _broken(what: str, dist: str | None, others: list[str]) -> None:
    """A plugin that cannot be used: under ``GAME_STRICT_PLUGINS`` a :class:`PluginError`,
    else one warning line on stderr (once per message) and the plugin is skipped."""
    if strict_plugins():
        raise PluginError(f"{what} (GAME_STRICT_PLUGINS is set)")
    if what in _warned:
        return
    _warned.add(what)
    keep = ",".join(others)
    how = (f"remove it with `pip uninstall {dist}`, or load only the others with "
           f"GAME_LOAD_PLUGINS={keep!r}" if dist else
           f"load only the plugins you need with GAME_LOAD_PLUGINS={keep!r}")
    sys.stderr.write(f"Warning: {what}; skipped it: {how} "
                     f"({STRICT_ENV}=1 makes this an error)\n")
    sys.stderr.flush()


def _reason(exc: BaseException) -> str:
    if isinstance(exc, SystemExit):
        return f"it called sys.exit({exc.code!r})"
    return f"{type(exc).__name__}: {one_line(exc)}"


def plugin_manager() -> pluggy.PluginManager:
    """The process-wide plugin manager, loading plugins on first use.

    A plugin that cannot be imported (an exception, or ``sys.exit``, at import) or that
    implements hooks wrongly is skipped with one warning line on stderr, so one broken
    distribution does not disable every command; under ``GAME_STRICT_PLUGINS=1`` it is a
    :class:`PluginError` instead. ``GAME_LOAD_PLUGINS`` naming a distribution that is not
    installed warns, listing the installed ones.
    """
    global _pm
    if _pm is not None:
        return _pm
    pm = pluggy.PluginManager("game")
    pm.add_hookspecs(hookspecs)
    allowed = os.environ.get("GAME_LOAD_PLUGINS")
    wanted = None if allowed is None else {_normalise(n) for n in allowed.split(",") if n.strip()}
    found = []
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        dist = ep.dist.name if ep.dist is not None else None
        found.append((ep, dist, ep.dist.version if ep.dist is not None else ""))
    installed = sorted({dist or ep.name for ep, dist, _ in found})
    if wanted:
        known = {_normalise(n) for ep, dist, _ in found for n in (dist or ep.name, ep.name)}
        for name in sorted(wanted - known):
            _warn_once(f"Warning: GAME_LOAD_PLUGINS names {name!r}, which is not installed; "
                       f"installed plugins: {', '.join(installed) or 'none'}")
    loading = [(ep, dist, version) for ep, dist, version in found
               if wanted is None or {_normalise(dist or ep.name), _normalise(ep.name)} & wanted]
    for ep, dist, version in loading:
        label = f"{dist} {version}".strip() if dist else ep.name
        others = [d for d in dict.fromkeys(dd or e.name for e, dd, _ in loading)
                  if d != (dist or ep.name)]
        try:
            module = ep.load()
        except (Exception, SystemExit) as exc:  # a broken plugin must not stop every command
            _broken(f"plugin {ep.name!r} ({label}) failed to load ({_reason(exc)})", dist,
                    others)
            continue
        try:
            pm.register(module, name=ep.name)
            pm.check_pending()
        except (ValueError, pluggy.PluginValidationError) as exc:
            if pm.get_plugin(ep.name) is module:
                pm.unregister(module)
            _broken(f"plugin {ep.name!r} ({label}) implements its hooks wrongly "
                    f"({one_line(exc)})", dist, others)
            continue
        _dists[ep.name] = (dist or ep.name, version)
    for name in DEFAULT_PLUGINS:
        pm.register(importlib.import_module(name), name=name)
        _dists[name] = ("game-core", __version__)
    _pm = pm
    return pm


def _warn_once(line: str) -> None:
    if line not in _warned:
        _warned.add(line)
        sys.stderr.write(line + "\n")
        sys.stderr.flush()


def call_hook(pm: pluggy.PluginManager, hook: str, **kwargs: Any) -> None:
    """Call every implementation of ``hook`` (in pluggy's order), each on its own: one that
    raises is skipped with a warning (an error under ``GAME_STRICT_PLUGINS``)."""
    for impl in reversed(getattr(pm.hook, hook).get_hookimpls()):
        try:
            impl.function(**kwargs)
        except (Exception, SystemExit) as exc:
            _hook_failed(impl.plugin_name, hook, exc)


def _hook_failed(plugin_name: str, hook: str, exc: BaseException) -> None:
    dist, version = _dists.get(plugin_name, (plugin_name, ""))
    label = f"{dist} {version}".strip()
    others = sorted({d for n, (d, _) in _dists.items() if d not in (dist, "game-core")})
    _broken(f"plugin {plugin_name!r} ({label}) failed in its {hook} hook ({_reason(exc)})",
            None if dist == "game-core" or plugin_name not in _dists else dist, others)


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
    _warned.clear()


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
                before = list(registered.get(kind, ()))
                try:
                    impl.function(register=self._registrar(kind, plugin_name, registered))
                except (Exception, SystemExit) as exc:
                    # a hook that raises registers nothing: what it registered before
                    # raising is taken back, so a built-in of the same name is not shadowed
                    for name in registered.get(kind, [])[len(before):]:
                        self.components[kind].pop(name, None)
                    registered[kind] = before
                    _hook_failed(plugin_name, f"register_{kind}", exc)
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
    try:
        specs = specs_of(options)
    except (TypeError, ValueError) as exc:
        raise PluginError(
            f"plugin {plugin!r} registered {SINGULAR[kind]} {name!r} with a bad option: {exc}"
        ) from None
    defaults = {key: spec.default for key, spec in specs.items()}
    return Component(kind, name, plugin, factory, defaults, help, specs)


def registry() -> Registry:
    """The registry of all loaded plugins' components (built once, rebuilt after changes)."""
    global _registry
    if _registry is None:
        _registry = Registry(plugin_manager())
    return _registry

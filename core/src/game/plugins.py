"""The plugin manager: entry-point loading, default plugins, and the component registry.

Plugins are found through the entry-point group ``game.plugins`` and loaded lazily, once, on
the first call to :func:`plugin_manager` or :func:`registry`. ``GAME_LOAD_PLUGINS=a,b``
restricts loading to those distributions (or entry-point names); an empty value loads none.
The built-in components (archives, executors, generic descriptors) are an ordinary default
plugin, :mod:`game.builtins`, whose hooks are ``trylast``: when two plugins register a
component of the same kind and name, the first registration wins, so a user's plugin
overrides a built-in; the registry remembers each such shadowing (:class:`Shadowing`) and
``game plugins`` lists it.

The ``register`` callable each hook receives:

- ``register_search_spaces``, ``register_variations``, ``register_evaluators``,
  ``register_renderers``, ``register_descriptors``:
  ``register(name, factory, options=None, help="")``; ``options`` maps each option the
  component accepts to its default (the type of the default is the option's type), or to a
  :class:`game.Option` that gives the default with the values accepted
  (``Option(5, min=2, max=1000)``, ``Option("trade", choices=("trade", "random"))``);
- ``register_archives``, ``register_executors``, ``register_loggers``,
  ``register_studies``, ``register_report_sections``: ``register(name, factory, help="")``
  (a logger's factory: see :mod:`game.loggers`; a study's returns a
  :class:`game.studies.Study`; a report section's factory is the section itself, a function
  of the report's context returning a section or None);
- ``register_domains``: ``register(name, *, search_space, variation, evaluator,
  renderer=None, descriptors, options=None, config=None, presets=None, help="",
  score=None)``, naming
  registered components; each component receives, as keyword arguments, the ``domain.*``
  options it declared itself; the domain's ``options`` override those defaults for this
  domain (every key must be declared by one of its components); ``config`` the core settings
  it recommends (e.g. a smaller budget), ``presets`` named configurations such as the
  paper's settings.

A registration that breaks these rules (a bad name, a factory that cannot be called, an
argument ``register`` does not take or a required one missing, the same name twice from one
plugin, bad ``options``) stops that hook as any exception does: what the hook registered is
taken back, and one line names the plugin, its distribution and the bad argument, e.g.
``plugin 'foo' (game-foo 0.1) registered evaluator 'x' with an unknown argument 'phenotyp'
(allowed: factory, options, help)``: a warning (the hook is skipped), an error under
``GAME_STRICT_PLUGINS``.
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

from . import hookspecs
from ._version import __version__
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
    "loggers",
    "studies",
    "report_sections",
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
    "loggers": "logger",
    "studies": "study",
    "report_sections": "report section",
    "domains": "plugin",
}

#: what ``register`` takes after the name, per kind, in positional order (see the docstring)
ARGUMENTS: dict[str, tuple[str, ...]] = {
    **{kind: ("factory", "options", "help") for kind in COMPONENT_KINDS},
    "archives": ("factory", "help"),
    "executors": ("factory", "help"),
    "loggers": ("factory", "help"),
    "studies": ("factory", "help"),
    "report_sections": ("factory", "help"),
    "domains": ("search_space", "variation", "evaluator", "renderer", "descriptors", "options",
                "config", "presets", "help", "score"),
}
_REQUIRED: dict[str, tuple[str, ...]] = {kind: ("factory",) for kind in COMPONENT_KINDS}
_REQUIRED["domains"] = ("search_space", "variation", "evaluator")
#: a component name: what ``--set archive=NAME``, ``--descriptor NAME`` and comma lists can hold
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]*")


class _RegistrationError(PluginError):
    """A ``register`` call that breaks the rules; its message names the plugin already."""


@attrs.frozen
class FirstParty:
    """A distribution of this repository: what it registers, so that an unknown name it
    provides tells the user what to install."""

    distribution: str
    #: its folder in a clone of GAME (``pip install ./plugins/wrestling``)
    folder: str
    #: kind -> the names it registers
    components: Mapping[str, tuple[str, ...]]


#: The first-party plugins and the names each registers, the one table the hint of an unknown
#: name reads (tests/core/test_discovery.py keeps it equal to what each registers).
FIRST_PARTY: tuple[FirstParty, ...] = (
    FirstParty("game-wrestling", "plugins/wrestling", {
        **dict.fromkeys(("domains", "search_spaces", "variations", "evaluators", "renderers"),
                        ("wrestling",)),
        "descriptors": ("positions", "handcrafted"), "studies": ("wrestling-variants",)}),
    FirstParty("game-parabellum", "plugins/parabellum", {
        **dict.fromkeys(("domains", "search_spaces", "variations", "evaluators", "renderers"),
                        ("parabellum",)),
        "descriptors": ("parabellum-positions", "parabellum-handcrafted"),
        "studies": ("parabellum-variants", "parabellum-bt-vs-neural"),
        "report_sections": ("atomic-usage",)}),
    FirstParty("game-hearthbreaker", "plugins/hearthbreaker", {
        **dict.fromkeys(("domains", "search_spaces", "variations", "evaluators"),
                        ("hearthbreaker",)),
        "descriptors": ("mana",), "studies": ("hearthbreaker-game-vs-me",),
        "report_sections": ("vs-starting",)}),
    FirstParty("game-clip", "plugins/clip_descriptor",
               {"descriptors": ("clip", "efficientnet-lite0")}),
    FirstParty("game-pettingzoo", "plugins/pettingzoo", dict.fromkeys(
        ("domains", "search_spaces", "evaluators", "renderers"), ("pettingzoo",))),
    FirstParty("game-openspiel", "plugins/openspiel", dict.fromkeys(
        ("domains", "search_spaces", "evaluators", "renderers"), ("openspiel",))),
)


def install_hint(kind: str | None, name: str) -> str:
    """What to add to the one line that refuses the unknown ``name`` of ``kind`` (any kind
    when None): ``; it is provided by game-clip: pip install game-clip (...)`` when a
    first-party distribution registers it, else ``""``.

    The hint says so when that distribution is installed but was not loaded
    (``GAME_LOAD_PLUGINS`` leaves it out, or it failed to load).
    """
    kinds = KINDS if kind is None else (kind,)
    found = next((fp for fp in FIRST_PARTY for k in kinds if name in fp.components.get(k, ())),
                 None)
    if found is None:
        return ""
    dist = found.distribution
    said = f"; it is provided by {dist}"
    if dist not in _installed:
        return (f"{said}: pip install {dist} (from a clone of GAME: pip install "
                f"./{found.folder})")
    allowed = os.environ.get("GAME_LOAD_PLUGINS")
    if dist not in {d for d, _ in _dists.values()} and allowed is not None and \
            not _installed[dist] & {_normalise(n) for n in allowed.split(",")}:
        return f"{said}, installed but not loaded: GAME_LOAD_PLUGINS={allowed!r} leaves it out"
    return (f"{said}, installed but it did not register it (see the warning above; "
            f"{STRICT_ENV}=1 makes it an error)")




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
class Shadowing:
    """Two plugins registered a component of the same kind and name: ``plugin``'s is used,
    ``shadowed``'s is not (the first registration wins; built-ins come last)."""

    kind: str
    name: str
    plugin: str
    shadowed: str


@attrs.frozen
class PluginInfo:
    """What ``game plugins`` prints for one plugin.

    ``components``: kind -> the names it registered that are used; ``shadows``: kind -> name
    -> the plugin whose component of that name this one's hides; ``shadowed``: kind -> name ->
    the plugin whose component hides this one's (that name is then not in ``components``).
    """

    name: str
    distribution: str
    version: str
    components: Mapping[str, list[str]]
    shadows: Mapping[str, Mapping[str, str]] = attrs.field(factory=dict)
    shadowed: Mapping[str, Mapping[str, str]] = attrs.field(factory=dict)


def _normalise(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


_pm: pluggy.PluginManager | None = None
_dists: dict[str, tuple[str, str]] = {}
_registry: Registry | None = None
_warned: set[str] = set()  # warning lines already printed by this process
#: every installed plugin's distribution, loaded or not -> its and its entry points' names
_installed: dict[str, set[str]] = {}

#: set (to 1) to make a broken plugin an error instead of a warning (plugin development)
STRICT_ENV = "GAME_STRICT_PLUGINS"


def strict_plugins() -> bool:
    """Whether ``GAME_STRICT_PLUGINS`` asks for a broken plugin to be an error (plugin
    development) instead of a warning and a skipped plugin."""
    return os.environ.get(STRICT_ENV, "").strip().lower() not in ("", "0", "false", "no", "off")


def _broken(what: str, dist: str | None, others: list[str], skipped: str = "it") -> None:
    """A plugin that cannot be used: under ``GAME_STRICT_PLUGINS`` a :class:`PluginError`,
    else one warning line on stderr (once per message) and the plugin (or what ``skipped``
    names) is skipped."""
    if strict_plugins():
        raise PluginError(f"{what} (GAME_STRICT_PLUGINS is set)")
    if what in _warned:
        return
    _warned.add(what)
    keep = ",".join(others)
    how = (f"remove it with `pip uninstall {dist}`, or load only the others with "
           f"GAME_LOAD_PLUGINS={keep!r}" if dist else
           f"load only the plugins you need with GAME_LOAD_PLUGINS={keep!r}")
    sys.stderr.write(f"Warning: {what}; skipped {skipped}: {how} "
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
    for ep, dist, _ in found:
        _installed.setdefault(dist or ep.name, {_normalise(dist or ep.name)}).add(
            _normalise(ep.name))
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


def _plugin_label(plugin_name: str) -> str:
    """How a one-line message names a plugin: ``plugin 'foo' (game-foo 0.1)``."""
    dist, version = _dists.get(plugin_name, (plugin_name, ""))
    return f"plugin {plugin_name!r} ({f'{dist} {version}'.strip()})"


def _hook_failed(plugin_name: str, hook: str, exc: BaseException) -> None:
    dist = _dists.get(plugin_name, (plugin_name, ""))[0]
    others = sorted({d for n, (d, _) in _dists.items() if d not in (dist, "game-core")})
    uninstall = None if dist == "game-core" or plugin_name not in _dists else dist
    if isinstance(exc, _RegistrationError):  # its message names the plugin and the argument
        _broken(one_line(exc), uninstall, others, skipped=f"its {hook} hook")
        return
    _broken(f"{_plugin_label(plugin_name)} failed in its {hook} hook ({_reason(exc)})",
            uninstall, others)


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
    _installed.clear()


class Registry:
    """Every component of every loaded plugin, by kind and name.

    ``shadowings``: every component hidden by another plugin's of the same kind and name.
    """

    def __init__(self, pm: pluggy.PluginManager):
        self.components: dict[str, dict[str, Any]] = {kind: {} for kind in KINDS}
        self.plugins: list[PluginInfo] = []
        self.shadowings: list[Shadowing] = []
        by_plugin: dict[str, dict[str, list[str]]] = {}
        for kind in KINDS:
            caller = getattr(pm.hook, f"register_{kind}")
            # pluggy calls implementations in reverse registration order, trylast ones last.
            for impl in reversed(caller.get_hookimpls()):
                plugin_name = impl.plugin_name
                registered = by_plugin.setdefault(plugin_name, {})
                before = list(registered.get(kind, ()))
                n_shadowings = len(self.shadowings)
                try:
                    impl.function(register=self._registrar(kind, plugin_name, registered))
                except (Exception, SystemExit) as exc:
                    # a hook that raises registers nothing: what it registered before
                    # raising is taken back, so a built-in of the same name is not shadowed
                    for name in registered.get(kind, [])[len(before):]:
                        self.components[kind].pop(name, None)
                    registered[kind] = before
                    del self.shadowings[n_shadowings:]
                    _hook_failed(plugin_name, f"register_{kind}", exc)
        for plugin_name in pm.list_name_plugin():
            name = plugin_name[0]
            dist, version = _dists.get(name, (name, ""))
            comps = {k: v for k, v in by_plugin.get(name, {}).items() if v}
            shadows: dict[str, dict[str, str]] = {}
            shadowed: dict[str, dict[str, str]] = {}
            for s in self.shadowings:
                if s.plugin == name:
                    shadows.setdefault(s.kind, {})[s.name] = s.shadowed
                if s.shadowed == name:
                    shadowed.setdefault(s.kind, {})[s.name] = s.plugin
            self.plugins.append(PluginInfo(name, dist, version, comps, shadows, shadowed))
        self.plugins.sort(key=lambda p: (p.distribution == "game-core", p.name))

    def _registrar(self, kind: str, plugin: str, registered: dict[str, list[str]]):
        table = self.components[kind]
        noun = "domain" if kind == "domains" else SINGULAR[kind]

        def register(*args: Any, **kwargs: Any) -> None:
            name = args[0] if args else kwargs.pop("name", None)
            if not isinstance(name, str) or not _NAME.fullmatch(name):
                problem = "without a name" if name is None or name == "" else (
                    f"with a bad name {_short(name)} (a name is letters, digits, '-' and '_', "
                    "starting with a letter or a digit)")
                article = "an" if noun[0] in "aeiou" else "a"
                raise _RegistrationError(
                    f"{_plugin_label(plugin)} registered {article} {noun} {problem}")
            what = f"{_plugin_label(plugin)} registered {noun} {name!r}"
            given = _bind(what, kind, args[1:], kwargs)
            item: Component | Domain
            if kind == "domains":
                item = _domain(what, name, plugin, given)
            else:
                item = _component(what, kind, name, plugin, given)
            if name in table:  # the first registration wins: user plugins before built-ins
                if table[name].plugin == plugin:
                    raise _RegistrationError(f"{what} twice")
                self.shadowings.append(Shadowing(kind, name, table[name].plugin, plugin))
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
                f"{install_hint(kind, name)}"
            ) from None


def _short(value: Any) -> str:
    """A value as a one-line message shows it: its repr, folded and cut at 60 characters."""
    text = " ".join(repr(value).split())
    return text if len(text) <= 60 else text[:57] + "..."


def _bind(what: str, kind: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> dict[str, Any]:
    """The arguments of one ``register`` call after the name, by name (see :data:`ARGUMENTS`)."""
    allowed = ARGUMENTS[kind]
    if len(args) > len(allowed):
        raise _RegistrationError(
            f"{what} with {len(args)} positional arguments after the name (register takes "
            f"at most {len(allowed)}: {', '.join(allowed)})")
    given = dict(zip(allowed, args, strict=False))
    for key, value in kwargs.items():
        if key not in allowed:
            raise _RegistrationError(
                f"{what} with an unknown argument {key!r} (allowed: {', '.join(allowed)})")
        if key in given:
            raise _RegistrationError(f"{what} with the argument {key!r} given twice")
        given[key] = value
    for key in _REQUIRED[kind]:
        if key not in given:
            raise _RegistrationError(f"{what} without the argument {key!r}")
    help_ = given.get("help", "")
    if not isinstance(help_, str):
        raise _RegistrationError(f"{what} with a help that is not a string: {_short(help_)}")
    return given


def _mapping(what: str, key: str, value: Any) -> Mapping[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, Mapping) or not all(isinstance(k, str) for k in value):
        raise _RegistrationError(
            f"{what} with {key}= that is not a mapping of names: {_short(value)}")
    return value


def _domain(what: str, name: str, plugin: str, given: dict[str, Any]) -> Domain:
    for key in ("search_space", "variation", "evaluator", "renderer"):
        value = given.get(key)
        if not (value is None and key == "renderer") and (
                not isinstance(value, str) or not value):
            raise _RegistrationError(
                f"{what} with {key}= that is not a component name: {_short(value)}")
    descriptors = given.get("descriptors", ())
    if not isinstance(descriptors, list | tuple) or not all(  # a lone str is not a list
            isinstance(d, str) and d for d in descriptors):
        raise _RegistrationError(
            f"{what} with descriptors= that is not a list of descriptor names: "
            f"{_short(descriptors)}")
    presets = _mapping(what, "presets", given.get("presets"))
    for preset, settings in presets.items():
        _mapping(what, f"presets[{preset!r}]", settings)
    score = given.get("score")
    if score is not None and not callable(score):
        raise _RegistrationError(f"{what} with a score that is not callable: {_short(score)}")
    return Domain(
        name, plugin, given["search_space"], given["variation"], given["evaluator"],
        given.get("renderer"), tuple(descriptors),
        _mapping(what, "options", given.get("options")),
        _mapping(what, "config", given.get("config")), presets, given.get("help", ""), score)


def _component(what: str, kind: str, name: str, plugin: str, given: dict[str, Any]) -> Component:
    factory = given["factory"]
    if not callable(factory):
        raise _RegistrationError(
            f"{what} with a factory that is not callable: {_short(factory)}")
    options = _mapping(what, "options", given.get("options"))
    specs = {}
    for key, value in options.items():
        if not key.isidentifier():
            raise _RegistrationError(
                f"{what} with a bad option name {key!r} (the factory receives each option as "
                "a keyword argument: a Python identifier)")
        try:
            specs[key] = specs_of({key: value})[key]
        except (TypeError, ValueError) as exc:
            raise _RegistrationError(f"{what} with a bad option {key!r}: {one_line(exc)}") \
                from None
    defaults = {key: spec.default for key, spec in specs.items()}
    return Component(kind, name, plugin, factory, defaults, given.get("help", ""), specs)


def registry() -> Registry:
    """The registry of all loaded plugins' components (built once, rebuilt after changes)."""
    global _registry
    if _registry is None:
        _registry = Registry(plugin_manager())
    return _registry

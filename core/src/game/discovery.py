"""What ``game info`` and ``game run --dry-run`` print: the installed domains and components
with their help, options and presets, and a resolved configuration as a TOML file.

:func:`lookup` turns the words of ``game info [KIND] [NAME]`` into plain data (what ``--json``
prints), :func:`render` into text; :func:`config_toml` writes a run's configuration as the
``--config`` file that runs it again.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

import click

from .config import COMPONENT_KEYS, KIND, PRESETS, TABLES
from .errors import UnknownComponent
from .options import Option, as_option
from .plugins import ARGUMENTS, COMPONENT_KINDS, SINGULAR, Domain, Registry, install_hint

#: the words ``game info KIND`` takes (a plural or ``_`` for ``-`` too) -> the registry's kind
KIND_WORDS: dict[str, str] = {
    "domain": "domains", "plugin": "domains",
    **{SINGULAR[kind].replace(" ", "-"): kind for kind in COMPONENT_KINDS},
}


def kind_of(word: str) -> str | None:
    """The registry kind a word of ``game info`` names (``descriptor``, ``search_spaces``),
    or None."""
    return KIND_WORDS.get(word.lower().replace("_", "-").removesuffix("s"))


def lookup(reg: Registry, words: tuple[str, ...]) -> list[dict[str, Any]]:
    """What ``game info WORDS`` shows, as plain data: one entry per thing named.

    ``()``: every installed domain and component (one entry, ``{"kind": "all", ...}``);
    ``(KIND,)``: every one of that kind; ``(KIND, NAME)``: that one; ``(NAME,)``: the domain
    NAME, else every component of that name. Raises
    :class:`~game.errors.UnknownComponent` (one line, with the install hint of a name a
    first-party distribution provides) when nothing has that name.
    """
    if len(words) > 2:
        raise UnknownComponent(f"game info takes at most KIND NAME, got {len(words)} words")
    if not words:
        return [overview(reg, ("domains", *COMPONENT_KINDS))]
    kind = kind_of(words[0])
    if len(words) == 2:
        if kind is None:
            raise UnknownComponent(f"unknown kind {words[0]!r}; choose from: "
                                   f"{', '.join(KIND_WORDS)}")
        reg.get(kind, words[1])  # the one-line refusal of an unknown name
        return [describe(reg, kind, words[1])]
    if kind is not None:
        return [overview(reg, (kind,))]
    name = words[0]
    if name in reg.components["domains"]:
        return [describe(reg, "domains", name)]
    found = [describe(reg, k, name) for k in COMPONENT_KINDS if name in reg.components[k]]
    if not found:
        raise UnknownComponent(
            f"no installed domain or component is called {name!r} (`game info` lists them)"
            f"{install_hint(None, name)}")
    return found


def _source(reg: Registry, plugin: str) -> dict[str, str]:
    info = next((p for p in reg.plugins if p.name == plugin), None)
    if info is None:
        return {"plugin": plugin, "distribution": plugin, "version": ""}
    return {"plugin": plugin, "distribution": info.distribution, "version": info.version}


def overview(reg: Registry, kinds: tuple[str, ...]) -> dict[str, Any]:
    """Every domain and component of ``kinds``: name, one line of help, distribution."""
    return {"kind": "all", "components": {
        kind: [{"name": name, "help": reg.components[kind][name].help,
                "distribution": _source(reg, reg.components[kind][name].plugin)["distribution"]}
               for name in reg.names(kind)]
        for kind in kinds}}


def _option(spec: Option, declared_by: list[str] | None = None) -> dict[str, Any]:
    """One option as ``game info --json`` shows it: default (and as ``--set`` writes it),
    the values accepted, help, and for a domain's option the components that declare it."""
    out: dict[str, Any] = {"default": spec.default, "default_text": spec.default_text,
                           "accepts": spec.accepts, "help": spec.help}
    if declared_by is not None:
        out["declared_by"] = declared_by
    return out


def describe(reg: Registry, kind: str, name: str) -> dict[str, Any]:
    """One domain or component as plain data: its help, source, options and, for a domain,
    its components, descriptors, recommended settings and presets."""
    item = reg.components[kind][name]
    out: dict[str, Any] = {"kind": SINGULAR[kind] if kind != "domains" else "domain",
                           "name": name, "help": item.help, **_source(reg, item.plugin)}
    hidden = [s for s in reg.shadowings if s.kind == kind and s.name == name]
    if hidden:
        out["shadows"] = [_source(reg, s.shadowed)["distribution"] for s in hidden]
    if kind == "domains":
        return {**out, **_domain(reg, item)}
    if "options" not in ARGUMENTS[kind]:  # archives, executors, loggers: no options
        return out
    out["table"] = "descriptor" if kind == "descriptors" else "domain"
    out["options"] = {key: _option(spec) for key, spec in item.specs.items()}
    key = next(k for k in COMPONENT_KEYS if KIND[k] == kind)
    used = [d.name for d in reg.components["domains"].values()
            if (name in d.descriptors if kind == "descriptors" else getattr(d, key) == name)]
    out["domains"] = sorted(used)
    return out


def _flat(settings: Mapping[str, Any]) -> dict[str, Any]:
    """A preset or config as ``--set`` keys: ``{"components": {"descriptor": "clip"}}`` is
    ``{"components.descriptor": "clip"}``."""
    out: dict[str, Any] = {}
    for key, value in settings.items():
        if key in TABLES and isinstance(value, Mapping):
            out.update({f"{key}.{k}": v for k, v in value.items()})
        else:
            out[key] = value
    return out


def _domain(reg: Registry, domain: Domain) -> dict[str, Any]:
    components: dict[str, dict[str, Any] | None] = {}
    options: dict[str, dict[str, Any]] = {}
    for key in ("search_space", "variation", "evaluator", "renderer"):
        name = getattr(domain, key)
        if name is None:
            components[key] = None
            continue
        component = reg.components[KIND[key]].get(name)
        components[key] = {"name": name, "help": component.help if component else "",
                           "distribution": _source(reg, component.plugin)["distribution"]
                           if component else ""}
        for option, spec in (component.specs if component else {}).items():
            entry = options.setdefault(option, _option(spec, declared_by=[]))
            entry["declared_by"].append(key.replace("_", " "))
            entry["help"] = entry["help"] or spec.help
            if spec.accepts not in entry["accepts"].split(" and "):  # each must hold
                entry["accepts"] += f" and {spec.accepts}"
    for option, value in domain.options.items():  # the domain's own defaults for them
        if option in options:
            options[option].update(default=value, default_text=as_option(value).default_text)
    descriptors = []
    for name in domain.descriptors:
        entry = describe(reg, "descriptors", name) if name in reg.components["descriptors"] \
            else {"name": name, "help": "not installed", "options": {}}
        descriptors.append({k: entry.get(k) for k in ("name", "help", "distribution", "options")})
    presets = {}
    for name in sorted({*PRESETS, *domain.presets}):
        sets: dict[str, Any] = {}
        source = []
        if name in PRESETS:  # a domain's preset of a core preset's name refines it
            sets.update(_flat(PRESETS[name]))
            source.append("game-core")
        if name in domain.presets:
            sets.update(_flat(domain.presets[name]))
            source.append(_source(reg, domain.plugin)["distribution"])
        presets[name] = {"sets": sets, "from": source}
    return {"components": components, "descriptors": descriptors, "options": options,
            "config": _flat(domain.config), "presets": presets}


def _sets(settings: Mapping[str, Any]) -> str:
    return ", ".join(f"{k}={as_option(v).default_text}" for k, v in settings.items()) or "nothing"


def _option_rows(options: Mapping[str, Mapping[str, Any]]) -> list[tuple[str, str]]:
    rows = []
    for key, o in options.items():
        by = f"; {', '.join(o['declared_by'])}" if len(o.get("declared_by", ())) > 1 else ""
        text = f"{o['help']}  " if o["help"] else ""
        default = o["default_text"] if o["default_text"] != "" else '""'
        rows.append((key, f"{text}[default: {default}; {o['accepts']}{by}]"))
    return rows


def render(info: Mapping[str, Any]) -> str:
    """What ``game info`` prints for one entry of :func:`lookup`."""
    f = click.HelpFormatter()
    if info["kind"] == "all":
        for kind, items in info["components"].items():
            word = "NAME" if kind == "domains" else f"{SINGULAR[kind].replace(' ', '-')} NAME"
            title = "Domains" if kind == "domains" else SINGULAR[kind].capitalize() + "s"
            with f.section(f"{title} (game info {word})"):
                f.write_dl([(i["name"], f"{i['help']} ({i['distribution']})".lstrip())
                            for i in items] or [("(none)", "")])
        return f.getvalue()
    f.write_text(f"{info['kind']} {info['name']}: {info['help'] or '(no help)'}")
    f.write_text(f"from {info['distribution']} {info['version']} (plugin {info['plugin']!r})"
                 + (f"; hides the one of {', '.join(info['shadows'])}" if "shadows" in info
                    else ""))
    if info["kind"] != "domain":
        if info.get("domains"):
            f.write_text(f"used by the domain(s): {', '.join(info['domains'])}")
        if "options" in info:
            with f.section(f"Options (--set {info['table']}.KEY=VALUE)"):
                f.write_dl(_option_rows(info["options"]) or [("(none)", "")])
        return f.getvalue()
    with f.section("Components (swap one with --search-space, --variation, --evaluator, "
                   "--renderer NAME)"):
        f.write_dl([(key.replace("_", " "), "(none)" if c is None else
                     f"{c['name']}: {c['help']} ({c['distribution']})".replace(":  (", " ("))
                    for key, c in info["components"].items()])
    with f.section("Descriptors (--descriptor NAME; the first is the default)"):
        f.write_dl([(d["name"], f"{d['help']} ({d['distribution']})") for d in
                    info["descriptors"]] or [("(none)", "")])
    with f.section("Options (--set domain.KEY=VALUE; the domain's defaults)"):
        f.write_dl(_option_rows(info["options"]) or [("(none)", "")])
    for d in info["descriptors"]:
        if d["options"]:
            with f.section(f"Options of descriptor {d['name']} (--set descriptor.KEY=VALUE)"):
                f.write_dl(_option_rows(d["options"]))
    with f.section("Recommended settings (under presets, --config and --set)"):
        f.write_text(_sets(info["config"]))
    with f.section("Presets (--preset NAME, repeatable)"):
        f.write_dl([(name, f"{_sets(p['sets'])} ({', then '.join(p['from'])})")
                    for name, p in info["presets"].items()])
    f.write_paragraph()
    f.write_text(f"`game run --plugin {info['name']} --dry-run` prints the whole configuration "
                 "a run gets; `game settings` lists the core settings.")
    return f.getvalue()


_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _toml(value: Any) -> str:
    """One TOML value; ValueError for what TOML cannot hold (None)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        return repr(value) if math.isfinite(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, str):  # JSON's escapes are TOML's, but for DEL
        return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{_key(k)} = {_toml(v)}" for k, v in value.items()) + "}"
    raise ValueError(f"TOML has no value for {value!r}")


def _key(key: str) -> str:
    return key if _BARE_KEY.fullmatch(key) else json.dumps(key, ensure_ascii=False)


def config_toml(config: Mapping[str, Any], comments: Sequence[str] = ()) -> str:
    """``config`` (a :meth:`RunConfig.to_dict`) as a TOML file that ``--config`` reads back
    to the same configuration, after ``comments`` (``# `` lines). A None value (a domain
    without a renderer) has no TOML form: it is a comment, and leaving it out gives it."""
    lines = [f"# {c}" for c in comments]
    tables = {k: v for k, v in config.items() if k in TABLES and isinstance(v, Mapping)}
    for key, value in config.items():
        if key not in tables:
            lines.append(_line(key, value))
    for table, values in tables.items():
        lines += ["", f"[{table}]", *(_line(k, v) for k, v in values.items())]
    return "\n".join(lines) + "\n"


def _line(key: str, value: Any) -> str:
    try:
        return f"{_key(key)} = {_toml(value)}"
    except ValueError:
        return f"# {_key(key)}: none"

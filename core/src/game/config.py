"""Run configuration: defaults, presets, TOML files, ``--set`` overrides, validation, and the
construction of a run's components from it.

Precedence, lowest first: core defaults, the domain's recommended ``config``, presets in the
order given (core variants or the domain's own), the ``--config`` file, ``--set`` overrides,
then the explicit CLI flags (``--seed``, ``--descriptor``, ...). Keys use the paper's names;
domain options live under ``domain.``, descriptor options under ``descriptor.``, and the
choice of components under ``components.`` (``--descriptor NAME`` is
``components.descriptor=NAME``).

Every problem a user can cause raises :class:`ConfigError` with one line naming the problem
and the valid choices.
"""

from __future__ import annotations

import os
import tomllib
from collections.abc import Iterable, Mapping
from typing import Any

import attrs

from .components import check_compatible, check_declared, frame_timesteps
from .errors import ConfigError  # noqa: F401 (re-exported)
from .model import MAX_STORED_FEATURE
from .options import Option
from .plugins import PluginError, registry
from .schedule import schedule

FITNESS_MODES = ("so", "mo", "diversity")
SIDES_MODES = ("alternate", "each-once", "red", "blue")
#: the values of the core key ``describe_where``
DESCRIBE_WHERE = ("auto", "main", "workers")
COMPONENT_KEYS = ("search_space", "variation", "evaluator", "renderer", "descriptor")
#: the registry kind of each ``components.*`` key
KIND = {key: ("search_spaces" if key == "search_space" else key + "s") for key in COMPONENT_KEYS}
TABLES = ("domain", "descriptor", "components")

#: The paper's variants, each only configuration (DESIGN.md section 1).
PRESETS: dict[str, dict[str, Any]] = {
    "game-so": {"fitness": "so"},
    "game-mo": {"fitness": "mo"},
    "no-bootstrap": {"bootstrap": False},
    "diversity-only": {"fitness": "diversity"},
    "quality-only": {"archive": "single"},
    "game-cvt": {"archive": "cvt"},
    # one generation per side, each against n_task random opponents of the other side, with
    # the GAME run's total evaluations (n_gen x budget // 2 per side)
    "mtmb-me": {"sides": "each-once"},
    # the same with one task: MAP-Elites of each side against one fixed opponent
    "me": {"sides": "each-once", "n_task": 1},
    # n_init above any archive's capacity: the archive never holds n_init elites
    "random": {"n_init": 2**31 - 1},
}
#: The core settings, defined once: each key's default (whose type is the key's type), the
#: values it accepts and its one line of help, in the paper's words. Validation
#: (:func:`resolve`), ``game settings`` and README.md's table (:func:`settings_table`, kept
#: equal by tests/core/test_settings_documented.py) all read this table. Duel seeds are played
#: as uint32 by some domains (parabellum), so seeds stop at 2**32 - 1.
CORE_OPTIONS: dict[str, Option] = {
    "n_gen": Option(10, min=1, max=10**6, help=(
        "generations after the initial random Blue tasks (Red evolves in odd ones)")),
    "n_task": Option(50, min=1, max=10**6, help="tasks (opponents) per generation"),
    "n_cell": Option(20, min=1, max=10**6, help="cells per task's archive"),
    "budget": Option(20000, min=1, max=10**12, help=(
        "new evaluations per generation (bootstrap and tournament not counted)")),
    "n_init": Option(100, min=0, max=2**31 - 1, help=(
        "candidates are random while the multi-task archive holds fewer elites")),
    "bootstrap": Option(True, help=(
        "seed each generation's archives with the previous tournament's duels")),
    "fitness": Option("so", choices=FITNESS_MODES, help=(
        "`so`; `mo` (fitness, then smaller solution size); `diversity` (never replace on "
        "fitness; the next tasks are the elites closest to the K-means centroids, fitness "
        "unread)")),
    # any registered archive is accepted (checked against the registry in resolve)
    "archive": Option("growing", help=(
        "a registered archive: `growing` (the paper's), `cvt` (GAME-CVT: fixed uniform "
        "centroids, one set per run), `cvt-data` (ours: centroids fitted per generation), "
        "`single` (one elite per task)")),
    "seed": Option(0, min=0, max=2**32 - 1, help=(
        "the run's seed, split per generation and component; same seed and settings give the "
        "same run store content")),
    "eval_seed": Option(-1, min=-1, max=2**32 - 1, help=(
        "the seed every duel is played with (-1: the run's seed)")),
    "batch_size": Option(64, min=1, max=10**6, help=(
        "candidates made from one archive state and evaluated together (1 = strictly "
        "sequential)")),
    "checkpoint_every": Option(1000, min=1, max=10**12, help=(
        "evaluations between checkpoints inside a generation")),
    "store_all": Option(False, help=(
        "also store candidates that entered no archive, and every evaluation")),
    "init_tasks": Option("random", help=(
        "generation 0's Blue tasks (and the one-sided baselines' Red opponents): `random` "
        "(`n_task` random genomes) or a list the domain names (`SearchSpace.named_genomes`; "
        "hearthbreaker's `starting`: the side's class's starting deck)")),
    # the generations each mode makes are game.schedule's
    "sides": Option("alternate", choices=SIDES_MODES, help=(
        "`alternate` (GAME: each generation against the previous one's tasks); `each-once` "
        "(the MTMB-ME and ME baselines): generation 0 holds "
        "random (`init_tasks`) Blue opponents, 1 evolves Red against them, 2 holds Red "
        "opponents made the same way, 3 evolves Blue against them, each with "
        "`n_gen × budget // 2` evaluations (rounded down: the GAME run's total), no bootstrap; "
        "`red` / `blue`: one of those halves alone")),
    "describe_where": Option("auto", choices=DESCRIBE_WHERE, help=(
        "where the descriptor runs: `main` (the main process, on the frames the workers "
        "send back); `workers` (each worker describes the duels it played and returns only "
        "their behaviours, never frames; each loads its own copy of a model); `auto`: "
        "`workers` when the executor has more than one worker and the descriptor reads "
        "frames and allows it (`Descriptor.workers_ok`), else `main`. Results do not depend "
        "on it")),
    "describe_chunk": Option(16, min=1, max=10**6, help=(
        "duels of a batch described by one descriptor call, counted from the batch's first "
        "(valid or not); batches are cut for the workers only at multiples of it, so "
        "results do not depend on the number of workers")),
    "describe_resources": Option("", help=(
        "with `--executor dask` and the descriptor on the workers: a worker resource (e.g. "
        "`GPU`) that describing requires: each chunk of duels is played and rendered on a "
        "worker without it and described on one started with `dask worker --resources "
        "GPU=1` (the frames go from worker to worker, not through the main process); "
        "empty: each chunk is one task on any worker")),
}
#: each core key's default (read from :data:`CORE_OPTIONS`)
CORE_DEFAULTS: dict[str, Any] = {key: option.default for key, option in CORE_OPTIONS.items()}


def settings_rows() -> list[tuple[str, str]]:
    """``(key, text)`` per core setting for the terminal (``game settings``): the help, then
    ``[default: 10; int, 1 to 1000000]`` as click shows an option's default."""
    return [(key, f"{option.help.replace('`', '')}  "
                  f"[default: {option.default_text}; {option.accepts}]")
            for key, option in CORE_OPTIONS.items()]


def settings_table() -> str:
    """README.md's table of the core settings, in Markdown, rendered from :data:`CORE_OPTIONS`
    (``game settings --markdown`` prints it; a test keeps the README equal to it)."""
    lines = ["| key | default | accepts | meaning |", "|---|---|---|---|"]
    for key, option in CORE_OPTIONS.items():
        default = option.default_text
        if isinstance(option.default, str):
            default = f"`{default}`" if default else '`""`'  # `` would not render
        cells = (f"`{key}`", default, option.accepts, option.help)
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines)



@attrs.frozen
class RunConfig:
    """A validated run configuration (what the run store keeps and ``--resume`` reuses)."""

    plugin: str
    core: Mapping[str, Any]
    components: Mapping[str, str | None]
    domain: Mapping[str, Any]
    descriptor: Mapping[str, Any]

    def __getattr__(self, name: str) -> Any:
        try:
            return self.core[name]
        except KeyError:
            raise AttributeError(name) from None

    @property
    def duel_seed(self) -> int:
        """The seed every duel of the run is played with."""
        return self.core["seed"] if self.core["eval_seed"] < 0 else self.core["eval_seed"]

    def to_dict(self) -> dict[str, Any]:
        """Nested plain data, the shape of a ``--config`` TOML file."""
        return {
            "plugin": self.plugin,
            **self.core,
            "components": dict(self.components),
            "domain": dict(self.domain),
            "descriptor": dict(self.descriptor),
        }


def parse_value(text: str) -> Any:
    """A ``--set`` value: a TOML literal (``3``, ``true``, ``"a"``, ``[1, 2]``) or a bare string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_sets(items: Iterable[str]) -> dict[str, Any]:
    """``["a=1", "domain.x=2"]`` -> nested ``{"a": 1, "domain": {"x": 2}}``."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ConfigError(f"--set expects key=value, got {item!r}")
        _assign(out, key, parse_value(value.strip()))
    return out


def nest_sets(settings: Mapping[str, Any]) -> dict[str, Any]:
    """``{"a": 1, "domain.x": 2}`` -> nested ``{"a": 1, "domain": {"x": 2}}``: what
    :func:`parse_sets` makes of ``--set`` items, the values kept as given (not parsed)."""
    out: dict[str, Any] = {}
    for key, value in settings.items():
        _assign(out, str(key).strip(), value)
    return out


def _assign(out: dict[str, Any], key: str, value: Any) -> None:
    table, dot, rest = key.partition(".")
    if dot:
        if table not in TABLES:
            raise ConfigError(f"unknown config key {key!r}; tables are: {', '.join(TABLES)}")
        out.setdefault(table, {})[rest] = value
    else:
        out[key] = value


def load_file(path: str) -> dict[str, Any]:
    """A TOML config file as a dict; one-line error when it cannot be read."""
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except OSError as exc:
        raise ConfigError(f"cannot read config file {path}: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"config file {path} is not UTF-8 text (byte {exc.object[exc.start]:#04x} at "
            f"offset {exc.start}); save it as UTF-8"
        ) from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"config file {path} is not valid TOML: {exc}") from None


def _merge(base: dict[str, Any], layer: Mapping[str, Any]) -> None:
    for key, value in layer.items():
        if key in TABLES:
            if not isinstance(value, Mapping):
                raise ConfigError(f"config key {key!r} must be a table")
            base.setdefault(key, {}).update(value)
        else:
            base[key] = value


def _typed(key: str, value: Any, default: Any) -> Any:
    """``value`` checked against the type of ``default`` (ints are accepted for floats)."""
    if default is None:
        return value
    kind = type(default)
    if kind is bool:
        ok = isinstance(value, bool)
    elif kind is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif kind is float:
        ok = isinstance(value, int | float) and not isinstance(value, bool)
        value = float(value) if ok else value
    else:
        ok = isinstance(value, kind)
    if not ok:
        raise ConfigError(
            f"config key {key!r} must be of type {kind.__name__}, got {value!r}"
        )
    return value


def resolve(
    plugin: str | None,
    presets: Iterable[str] = (),
    file: Mapping[str, Any] | None = None,
    sets: Mapping[str, Any] | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> RunConfig:
    """Merge the configuration layers and validate them against the loaded plugins.

    Args:
        plugin: the domain name (``--plugin``); may come from the file instead.
        presets: preset names, applied in order.
        file: a parsed ``--config`` file.
        sets: parsed ``--set`` overrides.
        overrides: explicit flags, same shape (``{"seed": 3, "components": {...}}``).
    """
    file = dict(file or {})
    plugin = plugin or file.pop("plugin", None)
    file.pop("plugin", None)
    reg = registry()
    if not plugin:
        raise ConfigError(f"no plugin given; choose from: {', '.join(reg.names('domains'))}")
    try:
        domain = reg.get("domains", plugin)
    except PluginError as exc:
        raise ConfigError(str(exc)) from None

    merged: dict[str, Any] = dict(CORE_DEFAULTS)
    _merge(merged, domain.config)
    for name in presets:
        # a domain may refine a core preset of the same name (its own ``me`` baseline):
        # the core's settings first, then the domain's
        if name in PRESETS:
            _merge(merged, PRESETS[name])
        if name in domain.presets:
            _merge(merged, domain.presets[name])
        if name not in PRESETS and name not in domain.presets:
            choices = ", ".join(sorted({*PRESETS, *domain.presets}))
            raise ConfigError(f"unknown preset {name!r}; choose from: {choices}")
    for layer in (file, sets or {}, overrides or {}):
        _merge(merged, layer)

    components = {
        "search_space": domain.search_space,
        "variation": domain.variation,
        "evaluator": domain.evaluator,
        "renderer": domain.renderer,
        "descriptor": domain.descriptors[0] if domain.descriptors else None,
    }
    for key, value in merged.pop("components", {}).items():
        if key not in COMPONENT_KEYS:
            raise ConfigError(
                f"unknown config key 'components.{key}'; choose from: {', '.join(COMPONENT_KEYS)}"
            )
        components[key] = value
    # a domain's own components may be registered as "DOMAIN-NAME" (two domains can each have
    # a "handcrafted" descriptor): with --plugin DOMAIN, NAME means DOMAIN-NAME when that is
    # registered. The stored config keeps the full name.
    for key, name in components.items():
        if isinstance(name, str) and f"{plugin}-{name}" in reg.components[KIND[key]]:
            components[key] = f"{plugin}-{name}"
    for key, name in components.items():
        if name is None and key in ("renderer",):
            continue
        if not isinstance(name, str):
            raise ConfigError(f"components.{key} must be a component name, got {name!r}")
        try:
            reg.get(KIND[key], name)
        except PluginError as exc:
            raise ConfigError(str(exc)) from None

    domain_given = merged.pop("domain", {})
    descriptor_given = merged.pop("descriptor", {})
    core: dict[str, Any] = {}
    for key, value in merged.items():
        if key not in CORE_DEFAULTS:
            raise ConfigError(
                f"unknown config key {key!r}; choose from: {', '.join(sorted(CORE_DEFAULTS))}, "
                "or domain.*, descriptor.*, components.*"
            )
        core[key] = _typed(key, value, CORE_DEFAULTS[key])
    if core["fitness"] not in FITNESS_MODES:
        raise ConfigError(
            f"unknown fitness {core['fitness']!r}; choose from: {', '.join(FITNESS_MODES)}"
        )
    if core["budget"] == 0:
        raise ConfigError(
            "config key 'budget' must be at least 1, got 0: a generation's archives are filled "
            "only by its new evaluations, so with no budget generation 1 has no elites"
        )
    for key, option in CORE_OPTIONS.items():
        option.check(key, core[key])
    try:
        reg.get("archives", core["archive"])
    except PluginError as exc:
        raise ConfigError(str(exc)) from None

    # domain.* options: the domain's own and those of its chosen components
    domain_defaults: dict[str, Any] = {}
    domain_specs: dict[str, list[Option]] = {}
    for key in ("search_space", "variation", "evaluator", "renderer"):
        if components[key] is not None:
            component = reg.get(KIND[key], components[key])
            for option, default in component.options.items():
                domain_defaults.setdefault(option, default)
            for option, spec in component.specs.items():
                domain_specs.setdefault(option, []).append(spec)
    for key, value in domain.options.items():
        if key not in domain_defaults:
            raise ConfigError(
                f"domain {plugin!r} sets option {key!r} that none of its components declares"
            )
        domain_defaults[key] = value
    descriptor = reg.get("descriptors", components["descriptor"])
    return RunConfig(
        plugin=plugin,
        core=core,
        components=components,
        domain=_options("domain", domain_defaults, domain_given, domain_specs),
        descriptor=_options("descriptor", dict(descriptor.options), descriptor_given,
                            {k: [v] for k, v in descriptor.specs.items()}),
    )


def _options(table: str, defaults: Mapping[str, Any], given: Mapping[str, Any],
             specs: Mapping[str, list[Option]]) -> dict[str, Any]:
    """The options of one table: defaults, then the given values, each typed and checked
    against every component that declares it (the defaults too: a domain's override or a
    default shared by two components must fit both)."""
    out = dict(defaults)
    for key, value in given.items():
        if key not in defaults:
            choices = ", ".join(f"{table}.{k}" for k in sorted(defaults)) or "none"
            raise ConfigError(f"unknown config key '{table}.{key}'; choose from: {choices}")
        out[key] = _typed(f"{table}.{key}", value, defaults[key])
    for key, value in out.items():
        for spec in specs.get(key, ()):
            spec.check(f"{table}.{key}", value)
    return out


@attrs.define
class Components:
    """The instantiated components of a run."""

    search_space: Any
    variation: Any
    evaluator: Any
    renderer: Any
    descriptor: Any
    archive_factory: Any
    timesteps: tuple[int, ...]
    #: kind ("evaluator", ...) -> the chosen component's name, for error messages
    names: dict[str, Any] = attrs.field(factory=dict)
    #: the options the descriptor was made with (its workers make their copies with them)
    descriptor_options: dict[str, Any] = attrs.field(factory=dict)
    #: the core keys ``describe_where``, ``describe_chunk`` and ``describe_resources``
    describe_where: str = "main"
    describe_chunk: int = 16
    describe_resources: str = ""


def build(config: RunConfig) -> Components:
    """Instantiate the run's components and check that they fit together (one-line errors)."""
    reg = registry()
    made: dict[str, Any] = {}
    descriptor_options: dict[str, Any] = {}
    for key in COMPONENT_KEYS:
        name = config.components[key]
        if name is None:
            made[key] = None
            continue
        component = reg.get(KIND[key], name)
        table = config.descriptor if key == "descriptor" else config.domain
        options = {k: v for k, v in table.items() if k in component.options}
        if key == "descriptor":
            descriptor_options = dict(options)
        try:
            made[key] = component.factory(**options)
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"{key.replace('_', ' ')} {name!r}: {exc}") from None
    try:
        check_compatible(
            made["search_space"], made["variation"], made["evaluator"], made["renderer"],
            made["descriptor"], {k: str(v) for k, v in config.components.items()},
        )
        made["descriptor"].bind(made["evaluator"], made["renderer"])
        check_declared(made["descriptor"], str(config.components["descriptor"]))
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    descriptor = made["descriptor"]
    if descriptor.per_side and (descriptor.dim < 2 or descriptor.dim % 2):
        raise ConfigError(
            f"descriptor {config.components['descriptor']!r} describes each side (per_side), "
            f"but its dimension {descriptor.dim} is not even"
        )
    init = config.core["init_tasks"]
    # the sides whose opponents init_tasks makes: those of the schedule's opponent generations
    # (Blue's for generation 0, and Red's for the one-sided baselines)
    init_sides = [step.side for step in schedule(config) if not step.evolve]
    for side in init_sides if init != "random" else ():
        named = made["search_space"].named_genomes(side)
        if init not in named:
            choices = ", ".join(["random", *sorted(named)])
            raise ConfigError(f"unknown init_tasks {init!r}; choose from: {choices}")
        if not named[init]:
            raise ConfigError(f"init_tasks {init!r} names an empty list of genomes ({side})")
        for genome in named[init]:
            reason = made["search_space"].validate(genome, side)
            if reason is not None:
                raise ConfigError(f"init_tasks {init!r} holds an invalid genome ({side}): "
                                  f"{reason}")
    n_frames = int(descriptor.n_frames or 0)
    n_steps = int(getattr(made["evaluator"], "n_steps", 1) or 0)
    if n_frames > n_steps:
        what = (f"descriptor.frames is {n_frames}" if "frames" in config.descriptor else
                f"descriptor {config.components['descriptor']!r} takes {n_frames} frames")
        raise ConfigError(
            f"{what}, more than the {n_steps} steps of evaluator "
            f"{config.components['evaluator']!r} (a duel has one frame per step); "
            f"choose at most {n_steps}"
        )
    archive = reg.get("archives", config.core["archive"]).factory
    timesteps = tuple(frame_timesteps(made["evaluator"].n_steps, made["descriptor"].n_frames))
    comps = Components(archive_factory=archive, timesteps=timesteps,
                       names=dict(config.components), descriptor_options=descriptor_options,
                       describe_where=config.core["describe_where"],
                       describe_chunk=config.core["describe_chunk"],
                       describe_resources=config.core["describe_resources"], **made)
    check_size(config, comps)
    return comps


#: K-means of a generation's elites into its next tasks: more operations per iteration than
#: this would not finish
KMEANS_WORK_LIMIT = 10**12


def physical_memory() -> int | None:
    """This machine's physical memory in bytes (None where the system does not say)."""
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return None


def estimate_memory(config: RunConfig, comps: Components,
                    on_workers: bool | None = None) -> dict[str, int]:
    """About how many bytes the big things of a run hold at once in the main process, by what
    holds them.

    ``archive``: the multi-task archive of a generation, and its checkpoint copy (elites'
    behaviours, the growing archive's centroids, unit centroids, pool and ``n_task x n_cell^2``
    distance matrices, the CVT archive's K-means sample); ``tasks``: the K-means that picks the
    next tasks (float64 behaviours); ``batch``: one batch of outcomes with their features,
    trajectories (``Evaluator.outcome_bytes``) and frames (uint8, and a float32 copy for the
    descriptor; not when the descriptor runs on the workers, ``on_workers``: by default
    when ``describe_where`` is ``workers``, since ``auto`` depends on the executor);
    ``tournament``: the previous tournament's duels, read whole for the bootstrap.
    """
    t, n, d = config.n_task, config.n_cell, int(comps.descriptor.dim)
    elites = t * n * (4 * d + 32)
    if config.archive == "single":
        extra = 0
    elif config.archive == "cvt":
        fit = max(10 * n, 100)
        extra = fit * (4 * d + 32) + 4 * n * d
    else:  # growing, and any plugin's archive: the growing archive's arrays as the guess
        extra = 3 * t * n * 4 * d + 4 * t * n * n + 80 * t * n
    features = sum(int(v) for v in dict(comps.evaluator.features).values())
    batch = min(config.batch_size, max(config.budget, t * t))
    per_outcome = 2048 + 8 * features + 4 * d + int(getattr(comps.evaluator, "outcome_bytes", 0))
    if on_workers is None:
        on_workers = config.core.get("describe_where") == "workers"
    if comps.timesteps and comps.renderer is not None and not on_workers:
        h, w, c = (int(x) for x in comps.renderer.frame_shape)
        per_outcome += 5 * len(comps.timesteps) * h * w * c
    stored = sum(min(int(v), MAX_STORED_FEATURE) for v in dict(comps.evaluator.features).values())
    return {
        "archive": 2 * (elites + extra),
        "tasks": 16 * t * n * d + 8 * t * n * t,
        "batch": batch * per_outcome,
        "tournament": t * t * (1024 + 8 * d + 24 * stored),
    }



def _bytes(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if n < 1024 or unit == "TiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    raise AssertionError  # pragma: no cover


_PARTS = {"archive": "archives", "tasks": "K-means of the elites", "batch": "a batch",
          "tournament": "the tournament"}


def check_size(config: RunConfig, comps: Components) -> None:
    """Refuse, in one line, a configuration that would not fit in this machine's memory or
    whose task selection would not finish (before anything is written or allocated)."""
    t, n, d = config.n_task, config.n_cell, int(comps.descriptor.dim)
    available = physical_memory()
    parts = estimate_memory(config, comps)
    total = sum(parts.values())
    if available and total > available:
        big = ", ".join(f"{_PARTS[name]} {_bytes(size)}" for name, size in
                        sorted(parts.items(), key=lambda kv: -kv[1]) if size >= total / 100)
        raise ConfigError(
            f"this configuration needs about {_bytes(total)} of memory ({big}), more than "
            f"the {_bytes(available)} this machine has; lower n_task, n_cell, batch_size or "
            f"the descriptor's dimension ({d})"
        )
    work = t * n * t * d
    if work > KMEANS_WORK_LIMIT:
        raise ConfigError(
            f"choosing the next tasks would cluster n_task x n_cell = {t * n} elites of "
            f"dimension {d} into {t} clusters with K-means, about {work:.1e} operations per "
            f"iteration (more than {KMEANS_WORK_LIMIT:.0e}: it would not finish); lower "
            "n_task, n_cell or the descriptor's dimension"
        )

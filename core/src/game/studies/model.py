"""A study as data: its arms, match-ups, scales and report sections (:class:`Study`).

A study is one of the paper's experiments: several **arms** (the variants it compares, each a
list of presets and settings on the study's domain), optionally several **match-ups** (the
settings that make separate problems of one domain, e.g. Hearthbreaker's five class pairs),
and **replications** (seeds). Every combination is one run, in its own run store. A study has
**scales**: ``smoke`` (seconds to minutes, for tests), ``small`` (the experiment's shape on
2 cores, at most about half an hour) and ``paper`` (the paper's settings and 3 replications).
Its report is a list of **sections**, each a function of the
:class:`~game.studies.report.StudyContext` (core ones in :mod:`game.studies.sections`, a
domain's own beside its plugin).

A run's settings are layered, lowest first: the domain's recommended settings, the scale's
presets, the arm's presets, the scale's settings, the arm's settings, the arm's settings for
this scale (``Arm.scales``), the match-up's settings, and the replication's seed
(``Scale.seed0 + replication``). A scale sizes every run (over a domain's ``paper`` preset,
say); it may not override what an arm's variant preset (``random``, ``me``, ...) defines
unless the arm sets that key again itself (refused at construction otherwise).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from typing import Any

import attrs

from ..config import PRESETS
from ..errors import ConfigError

SCALES = ("smoke", "small", "paper")
#: what each of the core's variant presets defines (a scale must not override it)
VARIANT_KEYS = {name: tuple(preset) for name, preset in PRESETS.items()}
#: a name of an arm, match-up or study: what a run's folder name is made of
NAME = re.compile(r"[a-z0-9][a-z0-9_-]*")


def _frozen_map(value: Mapping[str, Any] | None) -> dict[str, Any]:
    return dict(value or {})


@attrs.frozen
class Arm:
    """One variant the study compares.

    Attributes:
        name: its folder name (``game-so``): lower-case letters, digits, ``-`` and ``_``.
        label: its name in figures and findings (``GAME-SO``), default ``name``.
        presets: presets applied after the scale's (``("mtmb-me",)``).
        settings: ``--set`` settings (``{"components.descriptor": "positions"}``).
        scales: per scale, settings applied after ``settings`` (e.g. ME's cells at ``small``).
        help: what the paper calls it, in a line.
    """

    name: str
    label: str = ""
    presets: tuple[str, ...] = attrs.field(default=(), converter=tuple)
    settings: dict[str, Any] = attrs.field(factory=dict, converter=_frozen_map)
    scales: dict[str, dict[str, Any]] = attrs.field(factory=dict, converter=_frozen_map)
    help: str = ""

    @property
    def title(self) -> str:
        """Its label, or its name without one."""
        return self.label or self.name


@attrs.frozen
class StudyMatchup:
    """One problem of a domain the study runs every arm on (Hearthbreaker's class pairs).

    Attributes:
        name: its folder name (``warrior-warlock``).
        label: its name in figures (``Warrior vs Warlock``), default ``name``.
        settings: ``--set`` settings that make it (``{"domain.red_class": "warrior"}``).
    """

    name: str
    label: str = ""
    settings: dict[str, Any] = attrs.field(factory=dict, converter=_frozen_map)

    @property
    def title(self) -> str:
        """Its label, or its name without one."""
        return self.label or self.name


#: the match-up of a study that has none: one problem, named nothing in run folders
ONLY = StudyMatchup("", "")


@attrs.frozen
class Scale:
    """A size of a study.

    Attributes:
        seeds: replications (runs per arm and match-up).
        presets: applied to every run before the arm's (``("paper",)``).
        settings: applied to every run after the arm's presets.
        seed0: the first replication's seed.
        options: what the sections read besides the runs (``top``: best solutions per side
            and run in the joint tournament; ``robustness_seed``: the duel seed of the seed
            robustness replay, on the first replication of ``robustness_arm``; a domain
            section's own knobs).
        help: what it is for, in a line (with its time on 2 cores).
    """

    seeds: int = 1
    presets: tuple[str, ...] = attrs.field(default=(), converter=tuple)
    settings: dict[str, Any] = attrs.field(factory=dict, converter=_frozen_map)
    seed0: int = 0
    options: dict[str, Any] = attrs.field(factory=dict, converter=_frozen_map)
    help: str = ""


@attrs.frozen
class RunSpec:
    """One run of a study: an arm on a match-up with a seed, and where it goes."""

    arm: Arm
    matchup: StudyMatchup
    replication: int
    seed: int
    presets: tuple[str, ...]
    settings: dict[str, Any]

    @property
    def folder(self) -> str:
        """Its folder under the study's ``runs/``: ``ARM[--MATCHUP]--seed-N``."""
        parts = [self.arm.name, *([self.matchup.name] if self.matchup.name else []),
                 f"seed-{self.seed}"]
        return "--".join(parts)


@attrs.frozen
class Study:
    """One of the paper's experiments as data (module docstring).

    Attributes:
        name: ``game study run NAME``.
        plugin: the domain every run uses.
        arms: the variants, in the order figures show them.
        scales: ``smoke``, ``small`` and ``paper`` (each a :class:`Scale`).
        matchups: the problems every arm runs on; empty: one.
        sections: the report, in order: functions of the study context returning a
            ``Section`` or None (nothing to show).
        robustness_arm: the arm whose first replication gets the seed-robustness replay
            (the paper's: GAME-SO's first); empty: none.
        help: what it reproduces, in a line.
        paper: where the paper reports it (its sections, figures and tables).
        notes: where this study departs from the paper (e.g. the VEM), shown in the report.
        beyond_paper: True for a study of ours that is not one of the paper's experiments
            (e.g. behaviour trees against neural controllers): the core sections' findings
            then cite the paper's analogous measure without its claim.
    """

    name: str
    plugin: str
    arms: tuple[Arm, ...] = attrs.field(converter=tuple)
    scales: dict[str, Scale] = attrs.field(converter=_frozen_map)
    matchups: tuple[StudyMatchup, ...] = attrs.field(default=(), converter=tuple)
    sections: tuple[Callable[..., Any], ...] = attrs.field(default=(), converter=tuple)
    robustness_arm: str = ""
    help: str = ""
    paper: str = ""
    notes: tuple[str, ...] = attrs.field(default=(), converter=tuple)
    beyond_paper: bool = False

    def __attrs_post_init__(self) -> None:
        check_study(self)

    @property
    def problems(self) -> tuple[StudyMatchup, ...]:
        """Its match-ups, or the one unnamed problem."""
        return self.matchups or (ONLY,)

    def scale(self, name: str) -> Scale:
        """The scale ``name``; one line naming the choices otherwise."""
        if name not in self.scales:
            raise ConfigError(f"study {self.name!r} has no scale {name!r}; choose from: "
                              f"{', '.join(s for s in SCALES if s in self.scales)}")
        return self.scales[name]

    def runs(self, scale: str, seeds: int | None = None) -> list[RunSpec]:
        """Every run at ``scale`` (``seeds`` replications, default the scale's), match-up
        by match-up, then arm by arm, then seed by seed."""
        s = self.scale(scale)
        n = s.seeds if seeds is None else seeds
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ConfigError(f"seeds must be a whole number of at least 1, got {n!r}")
        out = []
        for m in self.problems:
            for arm in self.arms:
                settings = {**s.settings, **arm.settings, **arm.scales.get(scale, {}),
                            **m.settings}
                for r in range(n):
                    out.append(RunSpec(arm, m, r, s.seed0 + r, (*s.presets, *arm.presets),
                                       settings))
        return out

    def arm(self, name: str) -> Arm:
        """The arm ``name`` (its name or label)."""
        for a in self.arms:
            if name in (a.name, a.label):
                return a
        raise ConfigError(f"study {self.name!r} has no arm {name!r}")


def check_study(study: Study) -> None:
    """Refuse a malformed study in one line (a plugin's mistake, found at registration)."""
    what = f"study {study.name!r}"
    if not NAME.fullmatch(study.name):
        raise ConfigError(f"{what}: a study name is lower-case letters, digits, '-' and '_'")
    if not study.arms:
        raise ConfigError(f"{what} has no arms")
    for kind, items in (("arm", study.arms), ("match-up", study.matchups)):
        names = [i.name for i in items]
        for n in names:
            if not NAME.fullmatch(n) or "--" in n:
                raise ConfigError(f"{what}: bad {kind} name {n!r} (lower-case letters, digits, "
                                  "'-' and '_', no '--')")
        if len(set(names)) < len(names):
            raise ConfigError(f"{what}: two {kind}s share a name")
    for key in study.scales:
        if key not in SCALES:
            raise ConfigError(f"{what}: unknown scale {key!r}; scales are: {', '.join(SCALES)}")
    for key in SCALES:
        if key not in study.scales:
            raise ConfigError(f"{what} has no scale {key!r} (every study has "
                              f"{', '.join(SCALES)})")
    for key, s in study.scales.items():
        if not isinstance(s, Scale):
            raise ConfigError(f"{what}: scale {key!r} is not a game.studies.Scale")
    if study.robustness_arm and study.robustness_arm not in {a.name for a in study.arms}:
        raise ConfigError(f"{what}: robustness_arm {study.robustness_arm!r} is not one of its "
                          "arms")
    for section in study.sections:
        if not callable(section):
            raise ConfigError(f"{what}: a section is not callable: {section!r}")
    _check_variants_kept(study, what)


def _check_variants_kept(study: Study, what: str) -> None:
    """Refuse a scale that overrides what an arm's variant preset defines: a scale's
    settings come after the arms' presets (they size every run, e.g. over a domain's
    ``paper`` preset), so a scale setting ``n_init`` would silently turn the ``random``
    preset's arm into GAME. The arm must set such a key again in its own settings."""
    for arm in study.arms:
        for preset in arm.presets:
            defined = VARIANT_KEYS.get(preset, ())
            for scale_name, scale in study.scales.items():
                mine = {**arm.settings, **arm.scales.get(scale_name, {})}
                lost = [k for k in defined if k in scale.settings and k not in mine]
                if lost:
                    raise ConfigError(
                        f"{what}: scale {scale_name!r} sets {', '.join(lost)}, which arm "
                        f"{arm.name!r}'s variant preset {preset!r} defines; set it again in "
                        "the arm's settings, or leave it out of the scale")

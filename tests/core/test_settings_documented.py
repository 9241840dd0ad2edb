"""The core settings are defined once (``game.config.CORE_OPTIONS``): README.md's table,
``game settings`` and validation all come from it, and these tests fail when one drifts."""

import re
from pathlib import Path

import pytest
from click.testing import CliRunner
from game.cli import cli
from game.config import CORE_OPTIONS, ConfigError, resolve, settings_table
from game.options import Option

README = Path(__file__).resolve().parents[2] / "README.md"
REGENERATE = "regenerate it with `game settings --markdown`"


def readme_table() -> list[str]:
    """The lines of README.md's core settings table: from its ``| key |`` header to the first
    line that is not a table row."""
    lines = README.read_text(encoding="utf-8").splitlines()
    start = next((i for i, line in enumerate(lines) if line.startswith("| key |")), None)
    assert start is not None, f"README.md has no settings table (a '| key |' header); {REGENERATE}"
    end = start
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    return lines[start:end]


def test_readme_table_is_the_one_rendered_from_core_options():
    assert readme_table() == settings_table().splitlines(), (
        f"README.md's settings table differs from game.config.CORE_OPTIONS; {REGENERATE}")


def test_every_setting_has_one_line_of_help():
    for key, option in CORE_OPTIONS.items():
        assert option.help.strip(), f"core setting {key!r} has no help"
        assert "\n" not in option.help, f"core setting {key!r}: help is one line"


def test_readme_lists_every_setting_and_only_those():
    listed = [row.split("|")[1].strip().strip("`") for row in readme_table()[2:]]
    unknown = [key for key in listed if key not in CORE_OPTIONS]
    assert not unknown, f"README.md lists settings that do not exist: {unknown}"
    assert listed == list(CORE_OPTIONS), "README.md's table leaves out or reorders settings"


def test_game_settings_lists_every_key_with_its_default_and_markdown_is_the_readme():
    shown = CliRunner().invoke(cli, ["settings"], catch_exceptions=False)
    assert shown.exit_code == 0, shown.output
    entries: dict[str, str] = {}  # key: its text, the wrapped lines joined
    for line in shown.output.splitlines():
        if line and not line[0].isspace():
            key, _, line = line.partition(" ")
            entries[key] = ""
        entries[key] += " " + line.strip()
    assert list(entries) == list(CORE_OPTIONS), "`game settings` leaves out or reorders settings"
    for key, option in CORE_OPTIONS.items():
        assert f"[default: {option.default_text};" in entries[key], key
    assert "`" not in shown.output  # Markdown is for the README only
    markdown = CliRunner().invoke(cli, ["settings", "--markdown"], catch_exceptions=False)
    assert markdown.output == settings_table() + "\n"


@pytest.mark.parametrize("key", list(CORE_OPTIONS))
def test_validation_refuses_just_outside_what_the_table_says(key):
    option = CORE_OPTIONS[key]
    assert getattr(resolve("blotto", sets={key: option.default}), key) == option.default
    # each refusal names the key and the bound or choices that the table shows
    outside = []
    if option.min is not None:
        outside.append((option.min - 1, f"'{key}' must be at least {option.accepts.split()[1]}"))
    if option.max is not None:
        outside.append((option.max + 1, f"'{key}' must be at most {option.accepts.split()[-1]}"))
    if option.choices is not None:
        outside.append(("nope", option.accepts.removeprefix("one of ")))
    outside.append(([], f"'{key}' must be of type {type(option.default).__name__}"))
    for value, words in outside:
        with pytest.raises(ConfigError, match=re.escape(words)) as refused:
            resolve("blotto", sets={key: value})
        assert key in str(refused.value)


def test_accepts_says_type_bounds_and_choices_as_a_user_writes_them():
    assert Option(20, min=1, max=10**6).accepts == "int, 1 to 1000000"
    assert Option(3, min=2).accepts == "int, at least 2"
    assert Option(0.5, max=1.0).accepts == "float, at most 1"
    assert Option(0.5, min=0.0, max=1.5, finite=False).accepts == "float, 0 to 1.5, nan and inf too"
    assert Option("so", choices=("so", "mo")).accepts == "one of so, mo"
    assert Option(True).accepts == "bool" and Option(True).default_text == "true"
    assert Option("growing").accepts == "str"


def test_a_pipe_in_help_does_not_split_the_readme_row(monkeypatch):
    monkeypatch.setitem(CORE_OPTIONS, "x", Option(1, help="so | mo"))
    assert settings_table().splitlines()[-1] == r"| `x` | 1 | int | so \| mo |"

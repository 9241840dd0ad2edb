"""MkDocs hooks of the documentation site (mkdocs.yml ``hooks:``).

The guides include README.md's sections and the plugins' READMEs as they are, so their links
are written for GitHub: a repository path (``plugins/wrestling``) or an anchor of another
README section (``#reliability``). ``LINKS`` maps each to the site page that holds it. A link
that is missing here stays as it is and ``mkdocs build --strict`` (validation in mkdocs.yml)
fails naming it: add it to ``LINKS``.

The reference must render every name of ``game.__all__`` (``__version__`` aside) and every
hook of ``game.hookspecs``: a name or hook that no page renders is a warning, so a new export
or hook fails the strict build until it is documented.
The docstrings' Sphinx roles (``:class:`Archive```) are dropped from the pages, leaving the
code.
"""

from __future__ import annotations

import logging
import posixpath
import re

import game  # the docs venv installs game-core (.ci/docs)
from game import hookspecs

log = logging.getLogger("mkdocs.hooks.game")

#: README link target -> the page (relative to docs/) that holds it on the site
LINKS = {
    "#vision-embedding-descriptors-game-clip": "guides/vem.md",
    "#reliability": "guides/reliability.md",
    "#reproducing-the-paper": "guides/studies.md",
    "examples/blotto": "tutorial.md",
    "plugins/wrestling": "domains/wrestling.md",
    "plugins/parabellum": "domains/parabellum.md",
    "plugins/hearthbreaker": "domains/hearthbreaker.md",
    "plugins/clip_descriptor/README.md": "domains/clip.md",
    "plugins/pettingzoo": "domains/pettingzoo.md",
    "plugins/openspiel": "domains/openspiel.md",
    "docs/domains/parabellum.md#neural-controller": "domains/parabellum.md#neural-controller",
    "#analysing-runs": "guides/analysis.md",
    "CARDS.md": "domains/hearthbreaker-cards.md",
}

_LINK = re.compile(r"\]\(([^)\s]+)\)")
#: a Sphinx role before the code it marks, as Markdown renders ``:class:`Archive```
_ROLE = re.compile(r":(?:class|meth|func|attr|data|mod|exc|obj):(<code>)")

#: the anchor mkdocstrings gives a rendered object: ``id="game.model.Matchup"``
_ANCHOR = re.compile(r'id="(game\.[\w.]+)"')

#: the objects rendered so far, per page: {"reference/values.md": {"game.model.Matchup", ...}}
_rendered: dict[str, set[str]] = {}


def on_page_markdown(markdown, page, config, files):
    """Point the included READMEs' links at the site pages that hold their targets."""
    here = posixpath.dirname(page.file.src_uri)

    def relink(match):
        target = LINKS.get(match.group(1))
        if target is None:
            return match.group(0)
        return f"]({posixpath.relpath(target, here or '.')})"

    return _LINK.sub(relink, markdown)


def on_page_content(html, page, config, files):
    """Note the objects a page renders; drop the docstrings' Sphinx roles (``:class:`X```),
    which Markdown leaves as text before the code."""
    _rendered[page.file.src_uri] = set(_ANCHOR.findall(html))
    return _ROLE.sub(r"\1", html)


def on_post_build(config):
    """Warn (an error under ``--strict``) for each public name and hook no page renders."""
    rendered = set().union(*_rendered.values())
    names = {path.rsplit(".", 1)[-1] for path in rendered}
    for name in sorted(set(game.__all__) - names):
        if not name.startswith("__"):
            log.warning("game.%s is public (game.__all__) but no page renders it: add "
                        "'::: module.%s' to a page under docs/reference/", name, name)
    for name, spec in vars(hookspecs).items():
        if hasattr(spec, "game_spec") and f"game.hookspecs.{name}" not in rendered:
            log.warning("the hook %s is not rendered on docs/reference/hooks.md: give it a "
                        "docstring in game/hookspecs.py", name)

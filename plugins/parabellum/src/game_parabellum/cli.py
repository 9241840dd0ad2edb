"""``game parabellum ...``: the domain's own commands (the atomic vocabulary)."""

from __future__ import annotations

import json

import click
from game import CommandGroup


@click.group(cls=CommandGroup)
def parabellum() -> None:
    """The parabellum domain's own commands."""


@parabellum.command()
@click.option("--json", "as_json", is_flag=True, help="One JSON object: the atomics and counts.")
def atomics(as_json) -> None:
    """The reference's 628 behaviour-tree atomics (501 actions, 127 conditions), by id."""
    from . import atomics as A

    rows = [{"id": i, "kind": kind, "name": name, "qualifiers": list(quals),
             "text": A.text(i), "in_grammar": i in A.EXPRESSIBLE}
            for i, (kind, name, quals) in enumerate(A.ATOMICS)]
    if as_json:
        click.echo(json.dumps({"count": len(rows), "actions": A.N_ACTIONS,
                               "conditions": A.N_CONDITIONS, "per_name": A.counts_by_name(),
                               "in_grammar": len(A.EXPRESSIBLE), "atomics": rows}))
        return
    for r in rows:
        click.echo(f"{r['id']:4} {r['kind']:9} {r['text']}"
                   f"{'' if r['in_grammar'] else '   (not in the tree grammar)'}")
    per = ", ".join(f"{k} {v}" for k, v in A.counts_by_name().items())
    click.echo(f"{len(rows)} atomics: {A.N_ACTIONS} actions + {A.N_CONDITIONS} conditions "
               f"({per}); {len(A.EXPRESSIBLE)} in the tree grammar")

"""Generate ``data/cards.json``, the card pool's raw data, from HearthSim's hearthstone-data.

The pool is the ``VANILLA`` card set of hearthstone-data: the 382 collectible Basic and
Classic cards of the nine classes and neutrals as they were at the game's launch (2014), the
era Hearthbreaker simulated (today's Basic and Classic cards were rebalanced and spread over
the ``LEGACY``, ``EXPERT1`` and ``CORE`` sets). Basic cards are those of rarity ``FREE``.

Why a generated file shipped in the package rather than a cache built on first use: parsing
the card XML takes seconds (a worker must start in milliseconds), and a shipped file pins the
pool, so a run is reproducible whichever hearthstone-data version is installed; the test
``tests/hearthbreaker/test_cards.py`` checks that the file equals this generator's output.

Run ``python -m game_hearthbreaker.data_gen`` (needs the ``data`` extra) to regenerate it.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

#: the nine classes and their default heroes (deck codes name a hero card)
HEROES = {"warrior": "HERO_01", "shaman": "HERO_02", "rogue": "HERO_03",
          "paladin": "HERO_04", "hunter": "HERO_05", "druid": "HERO_06",
          "warlock": "HERO_07", "mage": "HERO_08", "priest": "HERO_09"}
PATH = Path(__file__).with_name("data") / "cards.json"
PREFIX = "VAN_"


def generate() -> dict[str, Any]:
    """The pool's raw data from the installed hearthstone-data (~5 s)."""
    from hearthstone import cardxml
    from hearthstone.enums import CardSet

    db, _ = cardxml.load(locale="enUS")
    cards = []
    for c in db.values():
        if not (c.collectible and c.card_set == CardSet.VANILLA):
            continue
        original = db.get(c.id.removeprefix(PREFIX))
        cards.append({
            "id": c.id,
            "dbf": c.dbf_id,
            # the same card in Wild (CS2_106 for VAN_CS2_106): deck codes may use either
            "wild_dbf": original.dbf_id if original is not None else None,
            "name": c.name,
            "class": c.card_class.name.lower(),
            "type": c.type.name.lower(),
            "rarity": c.rarity.name.lower(),
            "cost": c.cost,
            "atk": c.atk,
            # a weapon's durability: HEALTH or DURABILITY, depending on the data's age
            "health": (c.durability or c.health) if c.type.name == "WEAPON" else c.health,
            "race": c.race.name.lower() if c.race is not None and c.race.name != "INVALID"
            else "",
            "text": c.description or "",
        })
    cards.sort(key=lambda r: r["id"])
    heroes = {cls: {"id": hid, "dbf": db[hid].dbf_id} for cls, hid in HEROES.items()}
    import hearthstone_data

    version = getattr(hearthstone_data, "__version__", "")
    if not version:
        from importlib.metadata import version as dist_version

        version = dist_version("hearthstone-data")
    return {"source": f"hearthstone-data {version}, card set VANILLA, collectible",
            "heroes": heroes, "cards": cards}


def write(data: dict[str, Any], path: Path = PATH) -> None:
    """Write ``data`` to ``path`` atomically (a temporary file renamed into place)."""
    text = json.dumps(data, indent=0, sort_keys=True, ensure_ascii=False) + "\n"
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    with os.fdopen(fd, "w", encoding="utf-8") as fh:
        fh.write(text)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)


if __name__ == "__main__":
    write(generate())
    print(f"wrote {PATH}")

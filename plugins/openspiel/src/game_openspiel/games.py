"""Loading an OpenSpiel game by name and checking that GAME can play it.

``domain.game`` is a game string that OpenSpiel parses itself (``pyspiel.load_game``):
a registered name (``connect_four``) or a name with parameters in OpenSpiel's own syntax
(``connect_four(rows=5,columns=6)``, ``leduc_poker(players=2)``). Nothing in it is evaluated
as Python. A game GAME cannot play (unknown, not two-player, simultaneous-move, without the
tensor the policies read) is refused with one line (ValueError, which the core turns into a
``ConfigError``) before anything is written.
"""

from __future__ import annotations

import contextlib
import difflib
import functools
import os
import sys
import tempfile
from collections.abc import Iterator
from typing import Any

#: ``domain.input`` values: which tensor a policy reads
INPUTS = ("auto", "observation", "information_state")
#: games small enough for OpenSpiel's exact exploitability (the whole tree is walked)
EXPLOITABLE = ("kuhn_poker", "leduc_poker")


@contextlib.contextmanager
def _quiet_stderr() -> Iterator[None]:
    """Silence file descriptor 2 for a moment: OpenSpiel's C++ prints each error it raises
    (for an unknown parameter, a whole list) before Python sees the exception; ours is the
    one line the user gets."""
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError):  # no real stderr (a captured stream): nothing to silence
        yield
        return
    try:
        with tempfile.TemporaryFile() as sink:
            os.dup2(sink.fileno(), 2)
            try:
                yield
            finally:
                os.dup2(saved, 2)
    finally:
        os.close(saved)


def short_name(text: str) -> str:
    """The registered name of a game string: ``'connect_four(rows=5)'`` -> ``'connect_four'``."""
    return str(text).split("(", 1)[0].strip()


@functools.lru_cache(maxsize=32)
def load(text: str) -> Any:
    """The ``pyspiel.Game`` that ``text`` names, checked to be playable (else ValueError)."""
    import pyspiel

    text = str(text).strip()
    name = short_name(text)
    known = pyspiel.registered_names()
    if name not in known:
        close = difflib.get_close_matches(name, known, n=3)
        hint = f" (did you mean {', '.join(close)}?)" if close else ""
        raise ValueError(f"domain.game: unknown OpenSpiel game {name!r}{hint}; "
                         "e.g. connect_four, tic_tac_toe, kuhn_poker, leduc_poker")
    try:
        with _quiet_stderr():
            game = pyspiel.load_game(text)
    except pyspiel.SpielError as exc:
        reason = " ".join(str(exc).split())[:300]
        raise ValueError(f"domain.game: OpenSpiel cannot load {text!r}: {reason}") from None
    gtype = game.get_type()
    if game.num_players() != 2:
        raise ValueError(f"domain.game: {text!r} has {game.num_players()} players; GAME plays "
                         "two-player games (Red is player 0, Blue player 1)")
    if gtype.dynamics != pyspiel.GameType.Dynamics.SEQUENTIAL:
        raise ValueError(f"domain.game: {text!r} is a simultaneous-move game; only turn-based "
                         "(sequential) games are supported (OpenSpiel's "
                         "turn_based_simultaneous_game(game=...) wraps one as turn-based)")
    if not (gtype.provides_observation_tensor or gtype.provides_information_state_tensor):
        raise ValueError(f"domain.game: {text!r} provides no observation tensor for a policy "
                         "to read")
    return game


def input_kind(game: Any, choice: str) -> str:
    """The tensor a policy reads: ``"observation"`` or ``"information_state"``.

    ``auto``: the information-state tensor (perfect recall: everything the player has seen)
    for an imperfect-information game that provides one, else the observation tensor (for a
    perfect-information game the observation is the whole state).
    """
    import pyspiel

    if choice not in INPUTS:
        raise ValueError(f"domain.input must be one of {', '.join(INPUTS)}, got {choice!r}")
    gtype = game.get_type()
    if choice == "auto":
        imperfect = gtype.information != pyspiel.GameType.Information.PERFECT_INFORMATION
        if imperfect and gtype.provides_information_state_tensor:
            return "information_state"
        return "observation" if gtype.provides_observation_tensor else "information_state"
    provided = (gtype.provides_observation_tensor if choice == "observation"
                else gtype.provides_information_state_tensor)
    if not provided:
        raise ValueError(f"domain.input: {game} provides no {choice.replace('_', ' ')} tensor")
    return choice


def input_size(game: Any, kind: str) -> int:
    """The length of the flattened tensor of ``kind``."""
    return int(game.observation_tensor_size() if kind == "observation"
               else game.information_state_tensor_size())


def observer(game: Any, kind: str) -> Any:
    """An OpenSpiel observation object whose ``set_from(state, player)`` fills ``.tensor``
    (a float32 buffer, flat) in place: twice as fast as ``state.observation_tensor(p)``."""
    import pyspiel
    from open_spiel.python.observation import make_observation

    iig = (pyspiel.IIGObservationType(perfect_recall=True) if kind == "information_state"
           else None)
    return make_observation(game, iig)


def utility_scale(game: Any) -> float:
    """The largest absolute return of the game: returns divided by it lie in ``[-1, 1]``."""
    scale = max(abs(float(game.min_utility())), abs(float(game.max_utility())))
    return scale if scale > 0 else 1.0

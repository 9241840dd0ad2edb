"""Lineage: the ancestry of a solution back to its random origins, across generations.

Every solution that entered an archive is stored with its parents, and parents are always
drawn from archives, so the ancestry of any stored solution is complete.
"""

from __future__ import annotations

from ..rows import SolutionRow
from ..store import RunStore
from .tournament import AnalysisError


def ancestry(store: RunStore, solution_id: int) -> list[SolutionRow]:
    """The solution and all its ancestors, each once, from the solution to its oldest ones
    (breadth first: parents before grandparents), genomes decoded as JSON data."""
    first = store.solution(int(solution_id))
    if first is None:
        raise AnalysisError(f"solution {solution_id} does not exist in this run ({store.path})")
    out = [first]
    seen = {first.id}
    frontier = list(first.parents)
    while frontier:
        nxt: list[int] = []
        for sid in frontier:
            if sid in seen:
                continue
            seen.add(sid)
            row = store.solution(sid)
            if row is None:  # cannot happen in a store written by GAME; say so if it does
                raise store._damaged(f"ancestor {sid} of solution {solution_id} is not in the "
                                     "solutions table")
            out.append(row)
            nxt.extend(row.parents)
        frontier = nxt
    return out

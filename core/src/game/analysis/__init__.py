"""Analysis of runs, as the paper measures them (section "Measures" and the case studies).

Each step has one module, and the data passes through each once:

- :mod:`.tournament`: the intergenerational tournament, played or reused, as matrices, and
  Red's score in each duel;
- :mod:`.elo`: Elo of every task (batch maximum likelihood);
- :mod:`.points`: the duels as 2-D points (PCA of the behaviours, or a 2-D descriptor's
  plane) and the points a run store keeps;
- :mod:`.measures`: coverage and QD-score (per generation and cumulative), novelty, size,
  behavioural complexity;
- :mod:`.robustness`: seed robustness;
- :mod:`.results`: the results as values, :class:`~.results.Analysis` and
  :class:`~.results.Comparison`, with their JSON;
- :mod:`.pipeline`: :func:`analyze`, one run (tournament, scores, Elo, points, measures);
- :mod:`.compare`: :func:`~.compare.compare`, several runs (round-robin of their best);
- :mod:`.lineage`, :mod:`.replay`: a solution's ancestry, a duel re-simulated as video;
- :mod:`.report`: the HTML report, one module per section;
- :mod:`.commands`, :mod:`.report_cli`: the commands.
"""

from .pipeline import analyze

__all__ = ["analyze"]

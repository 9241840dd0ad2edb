"""The built-in components of game-core, registered as an ordinary default plugin.

Every hook here is ``trylast``, so a user's plugin that registers the same name wins.
"""

from __future__ import annotations

from .analysis.commands import analyze, compare, lineage
from .analysis.report_cli import replay, report
from .archives import CVTArchive, DataCVTArchive, GrowingArchive, SingleArchive
from .descriptors import FeaturesDescriptor, PixelsDescriptor
from .executors import ProcessExecutor, SerialExecutor
from .hookspecs import hookimpl
from .loggers import CsvLogger, JsonlLogger
from .neural import register as register_neural
from .options import Option
from .studies.commands import study


@hookimpl(trylast=True)
def register_archives(register):
    """The growing (Cluster-Elites-like), CVT (uniform, data-fitted) and single-elite archives."""
    register("growing", GrowingArchive, help="unstructured archive grown as in the paper (Alg. 3)")
    register("cvt", CVTArchive,
             help="fixed centroids, one set per run: k-means over uniform points of [0, 1)^dim "
                  "(the paper's GAME-CVT)")
    register("cvt-data", DataCVTArchive,
             help="ours: centroids fitted per generation by k-means over its first behaviours")
    register("single", SingleArchive, help="one elite per task (quality-only, MT-ME)")


@hookimpl(trylast=True)
def register_executors(register):
    """The serial and process-pool executors."""
    register("serial", SerialExecutor, help="evaluate in this process (tests, debugging)")
    register("process", ProcessExecutor, help="a pool of worker processes, one BLAS thread each")
    register("dask", _dask_executor, help="a Dask cluster: a new LocalCluster, or --scheduler")


def _dask_executor(**kwargs):
    """The dask executor, imported only when used (it needs the game-core[dask] extra)."""
    from .dask_executor import DaskExecutor

    return DaskExecutor(**kwargs)


@hookimpl(trylast=True)
def register_descriptors(register):
    """Generic descriptors that work with any domain."""
    register(
        "features",
        FeaturesDescriptor,
        options={"names": "", "metric": Option("euclidean", choices=("euclidean", "cosine")),
                 "per_side": False},
        help="concatenation of the evaluator's named features (comma-separated; '' for all); "
             "per_side: each feature is Red's half then Blue's, a side's archives hold its own",
    )
    register(
        "pixels",
        PixelsDescriptor,
        options={"frames": Option(5, min=1, max=100, help="frames per duel"),
                 "resolution": Option(16, min=1, max=256, help="pooled frames' side, pixels"),
                 "grayscale": False,
                 "metric": Option("cosine", choices=("euclidean", "cosine"))},
        help="average-pooled frames from the domain's renderer, concatenated",
    )


@hookimpl(trylast=True)
def register_variations(register):
    """The neural-policy operators (``game.neural``), for any domain whose genomes are MLP
    weights."""
    register_neural(register)


@hookimpl(trylast=True)
def register_loggers(register):
    """The csv and jsonl progress loggers (``game run --log csv:PATH``)."""
    register("csv", CsvLogger, help="a CSV line per batch and per generation, appended to PATH")
    register("jsonl", JsonlLogger,
             help="a JSON object per line, per batch and per generation, appended to PATH")


@hookimpl(trylast=True)
def register_commands(cli):
    """The analysis commands (analyze, compare, lineage, replay, report) and ``study``."""
    for command in (analyze, compare, lineage, replay, report, study):
        cli.add_command(command)

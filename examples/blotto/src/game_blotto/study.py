"""``blotto-variants``: GAME, its one-sided MTMB-ME baseline and random search on Colonel
Blotto, on two problems (3 and 5 battlefields): a study as a domain ships one.

A study is data (:class:`game.studies.Study`): arms (presets and settings), match-ups,
scales, and the sections of its report; ``game study run blotto-variants --scale smoke --out
DIR`` runs it in seconds and ``game study report DIR`` reports it.
"""

from game.studies import Arm, Scale, Study, StudyMatchup, sections

STUDY = Study(
    name="blotto-variants",
    plugin="blotto",
    help="GAME against MTMB-ME (one generation per side against random opponents, same "
         "evaluations) and Random, on Colonel Blotto with 3 and 5 battlefields",
    paper="the shape of the paper's Wrestling comparison (GAME, MTMB-ME, Random)",
    arms=(
        Arm("game", "GAME", help="GAME: the full algorithm"),
        Arm("mtmb-me", "MTMB-ME", presets=("mtmb-me",),
            help="one-sided MTMB-ME with the same total evaluations"),
        # every scale sets n_init (the archives are small): Random sets its own again
        Arm("random", "Random", presets=("random",), settings={"n_init": 2**31 - 1},
            help="random solutions only"),
        Arm("pixels", "GAME (pixels)", settings={"components.descriptor": "pixels"},
            help="GAME with the pooled frames as behaviours instead of the duel's features "
                 "(a descriptor swap, as the paper's GAME-SO (Positions))"),
    ),
    matchups=(
        StudyMatchup("fields-3", "3 battlefields", {"domain.fields": 3}),
        StudyMatchup("fields-5", "5 battlefields", {"domain.fields": 5}),
    ),
    scales={
        "smoke": Scale(seeds=2, settings={"n_gen": 3, "n_task": 4, "n_cell": 3, "budget": 60,
                                          "n_init": 10, "batch_size": 16,
                                          "checkpoint_every": 16},
                       options={"top": 3, "robustness_seed": 7},
                       help="seconds: for tests"),
        "small": Scale(seeds=3, settings={"n_gen": 4, "n_task": 10, "n_cell": 5,
                                          "budget": 1000, "n_init": 20},
                       options={"top": 10, "robustness_seed": 7},
                       help="about a minute on 2 cores"),
        "paper": Scale(seeds=3, settings={"n_gen": 10, "n_task": 50, "n_cell": 20,
                                          "budget": 20000, "n_init": 100},
                       options={"top": 10, "robustness_seed": 7},
                       help="the paper's Wrestling settings on Blotto"),
    },
    sections=(sections.overview, sections.measures("elo", "novelty"),
              sections.joint_coverage, sections.joint_elo, sections.generation_heatmap,
              sections.seed_robustness),
    robustness_arm="game",
)

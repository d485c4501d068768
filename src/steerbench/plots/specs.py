"""Which runs each runs figure shows: the one list the Snakefile and the plotting code share.

Each entry: the algorithms and the human model of its runs, the title, and optionally the metrics
column drawn (``value``, default the success rate), its axis label and a sentence for the caption.

No plotting imports here, so the Snakefile can read it cheaply.
"""

RUN_FIGURES = {
    "fig5": {
        "algorithms": ("steer", "steer_no_decay", "hil", "hg_dagger", "rlif"),
        "human": "stagnation",
        "title": "Success rate against environment steps, simulated humans (Fig. 5)",
    },
    "fig7": {  # the paper's Fig. 7 is for real people; here the simulated human of Fig. 5's runs
        "algorithms": ("steer", "steer_no_decay", "hil", "hg_dagger", "rlif"),
        "human": "stagnation",
        "title": "Cumulative intervention steps against environment steps, simulated humans (Fig. 7)",
        "value": "intervention_steps",
        "ylabel": "cumulative intervention steps",
        "note": "The paper's Fig. 7 counts real people's intervention steps; these are the simulated human's.",
    },
    "fig10": {
        "algorithms": ("steer", "pvp", "sirius", "iwr"),
        "human": "stagnation",
        "title": "STEER beside PVP, SIRIUS and IWR, simulated humans (Fig. 10)",
    },
}

RUN_TABLES = {  # tables made from the runs (a CSV and a Markdown page each); same keys as above
    "headline": {  # the paper's two claims, over Fig. 5's and Fig. 10's runs
        "algorithms": ("steer", "steer_no_decay", "hil", "hg_dagger", "rlif", "pvp", "iwr", "sirius"),
        "human": "stagnation",
        "title": "STEER's improvement in final success and the human effort to a success threshold",
    },
}


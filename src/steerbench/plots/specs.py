"""Which runs each runs figure shows: the one list the Snakefile and the plotting code share.

No plotting imports here, so the Snakefile can read it cheaply.
"""

RUN_FIGURES = {
    "fig5": {
        "algorithms": ("steer", "steer_no_decay", "hil", "hg_dagger", "rlif"),
        "human": "stagnation",
        "title": "Success rate against environment steps, simulated humans (Fig. 5)",
    },
    "fig10": {
        "algorithms": ("steer", "pvp", "sirius", "iwr"),
        "human": "stagnation",
        "title": "STEER beside PVP, SIRIUS and IWR, simulated humans (Fig. 10)",
    },
}

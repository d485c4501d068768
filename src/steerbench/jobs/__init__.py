"""The DAG's jobs as functions: what each ``steerbench`` subcommand does, callable from a test without argparse.

``cli.py`` only parses arguments and calls these; each Snakemake rule is one
subcommand.  ``demos.make_demos`` writes a task's demonstrations (scripted or
imported); ``expert.train_expert`` trains or installs an RLPD expert and
selects pi* and pi_h; ``run.learning_run`` composes a run (environment, expert
bundle, simulated human, algorithm, loop); ``fit.fit_humans`` fits the gates
and writes Table 1; ``ship.ship_runs`` copies runs' small tables for the
repository.
"""

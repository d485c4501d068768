# steerbench pipeline configuration.  Checked against
# workflow/schemas/config.schema.yaml before any job runs.
#
# The top-level blocks hold the defaults; `scales.<name>` blocks override any of
# them (merged key by key), and `scale:` picks which one applies.  Every result
# lands under results/<scale>/, so scales never mix.  Override on the command
# line with e.g. `snakemake --cores 2 --config scale=lite`.

scale: smoke             # smoke (default: every rule, tiny budgets) | lite | paper

tasks: [lift, can, square]   # which robosuite tasks the DAG builds (names: lift, can, square)

env:
  action_mode: osc_pose  # osc_pose: 7-D delta pose + gripper (sim experiments); position: 4-D xyz delta + gripper
  randomize_init: true   # true: object placement and arm pose re-sampled from the episode seed; false: one fixed initial state
  fixed_init_seed: 0     # the seed that defines the fixed initial state when randomize_init is false
  control_freq: 20       # Hz of the OSC controller (the paper: 20)
  horizon:               # steps before an episode is truncated, per task
    lift: 100
    can: 300
    square: 400

demos:
  n_episodes: 25         # successful scripted episodes kept per task (the paper warm-starts RLPD with 25)
  seed: 0                # episode i of the scripted expert is reset with seed + i
  max_attempts: 100      # give up (with an error) after this many failed episodes
  noise:                 # scripted-expert imperfection; 0 for clean demonstrations
    action_std: 0.0      # std of Gaussian noise added to the 6 arm dimensions of every command
    wrong_mode_prob: 0.0 # per-step probability of a wrong-mode correction burst (random push, gripper inverted)
    wrong_mode_steps: 5  # length of such a burst, in steps
  files:                 # your own robomimic low_dim HDF5 per task instead of scripted demos (null: scripted)
    lift: null
    can: null
    square: null

scales:
  smoke:
    demos:
      n_episodes: 3
  lite:
    demos:
      n_episodes: 25
  paper:
    demos:
      n_episodes: 25

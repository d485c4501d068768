# steerbench pipeline configuration.  Checked against
# workflow/schemas/config.schema.yaml before any job runs.
#
# The top-level blocks hold the defaults; `scales.<name>` blocks override any of
# them (merged key by key), and `scale:` picks which one applies.  Every result
# lands under results/<scale>/, so scales never mix.  Override on the command
# line with e.g. `snakemake --cores 2 --config scale=lite`.

scale: smoke             # smoke (default: every rule, tiny budgets) | lite | paper

tasks: [lift, can, square]   # which robosuite tasks the DAG builds (names: lift, can, square)

retrain_experts: false   # false: where the repository ships an expert (experts/<scale>/<task>/), install it and
                         # re-verify it on the test seeds; true: train every expert from its demos
expert_threads: 1        # cores per expert job (pinned); 1 lets `--cores 2` train two experts side by side,
                         # which measured faster in total than one job on both cores (README, "Both cores")

env:
  action_mode: osc_pose  # osc_pose: 7-D delta pose + gripper (sim experiments); position: 4-D xyz delta + gripper;
                         # osc_yaw: 5-D xyz delta, yaw delta (about the vertical) + gripper, onto osc_pose with zero
                         # roll/pitch deltas; or one per task: {lift: position, can: position, square: osc_pose}
  randomize_init: true   # true: object placement and arm pose re-sampled from the episode seed; false: one fixed initial state
  fixed_init_seed: 0     # the seed that defines the fixed initial state when randomize_init is false
  control_freq: 20       # Hz of the OSC controller (the paper: 20)
  horizon:               # steps before an episode is truncated, per task
    lift: 100
    can: 300
    square: 400
  placement:             # per task, the object's initial placement: null keeps robosuite's ranges; else a mapping of
                         # x_range, y_range ([low, high] metres, relative to robosuite's reference point) and yaw_range
                         # ([low, high] radians about the vertical), each null for robosuite's (Square's nut: any yaw)
    lift: null
    can: null
    square: null

demos:
  n_episodes: 25         # successful scripted episodes kept per task (the paper warm-starts RLPD with 25);
                         # or one count per task: {lift: 25, can: 100, square: 100}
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
  by_task: null          # per-task overrides of seed, max_attempts and noise (merged key by key), e.g.
                         # {square: {noise: {action_std: 0.1}}}; null: none

experts:                 # RLPD experts (pi*, Q*, V*, and the human's corrective policy pi_h)
  total_steps:           # env steps of training, per task
    lift: 100000
    can: 300000
    square: 500000
  random_steps: 0        # uniform random actions before the policy acts (demos make these unnecessary)
  start_training: 1000   # env steps collected before the first update
  eval_every: 5000       # env steps between evaluations (each saves a checkpoint)
  eval_episodes: 50      # seeded evaluation episodes of the deterministic policy per checkpoint
  eval_seed: 100000      # evaluation episode j resets with eval_seed + j (the same for every checkpoint)
  rise_eval_every: null  # env steps between evaluations while the curve rises (an evaluation or the recent
                         # training episodes reached rise_from, no evaluation yet above 70 %), so that a checkpoint near 60 % exists for pi_h;
                         # null: eval_every throughout
  rise_from: 0.2         # success that marks the start of the rise
  test_episodes: 100     # held-out episodes on which the selected pi* and pi_h are measured again (what counts)
  test_seed: 200000      # test episode j resets with test_seed + j (disjoint from the evaluation seeds)
  replay_capacity: 1000000  # online replay buffer size (Table 4: 1e6)
  bc_warmstart_steps: 0  # behaviour-cloning steps of the actor on the demos before RL (0: off, as in RLPD);
                         # squared error on the deterministic action, then a fresh Adam state for RL
  bc_lr: 3.0e-4          # Adam learning rate of the warm start
  bc_select_every: 0     # warm-start steps between rollouts of the clone on the selection episodes; the warm start
                         # ends with the best clone (robomimic's best-rollout checkpoint); 0: the last step's clone
  bc_select_episodes: 20 # seeded episodes per rollout check of the clone
  bc_select_seed: 150000 # selection episode j resets with bc_select_seed + j (disjoint from evaluation and test)
  critic_warmup_steps: 0 # env steps after start_training in which only the critic learns (keeps a BC actor intact)
  pi_h_select_episodes: 0  # more episodes for each checkpoint inside pi_h's band on the evaluation seeds; pi_h is then
                           # chosen on the pooled rate (on 50 episodes a 58 % checkpoint played 48 % on the test seeds); 0: off
  pi_h_select_seed: 250000 # pi_h selection episode j resets with this + j (disjoint from evaluation, selection and test)
  distill:               # after training, one actor fitted to what the best checkpoints do between them (Square's
                         # checkpoints fail on different initial states: docs/expert_recipes.md); it joins eval.csv as
                         # one more candidate (kind: distilled), at the env steps of training plus those it played
    teachers: 0          # how many of the best checkpoints (by evaluation success, 0 % left out) teach; 0: off
    episodes: 250        # collection seeds: on each, the teachers play best first until one succeeds; that episode is kept
    seed: 300000         # collection episode j resets with seed + j (disjoint from evaluation, selection and test)
    bc_steps: 30000      # fit of a fresh actor to the kept episodes (the warm start's loss and learning rate)
    dagger_rounds: 0     # then: the student plays each solved seed, that seed's teacher labels the states it visits,
    dagger_bc_steps: 15000  # and the student is fitted this many more steps on everything so far
  log_every: 1000        # env steps between progress lines
  seed: 0                # network initialisation, minibatch sampling and training episode seeds
  sac:                   # the learner; defaults are the paper's Table 4 and RLPD's
    hidden_dims: [256, 256, 256]  # MLP widths of actor and critics
    actor_hidden_dims: null  # the actor's own widths (e.g. [512, 512, 512]); null: hidden_dims
    actor_lr: 3.0e-4
    critic_lr: 3.0e-4
    temperature_lr: 3.0e-4
    discount: 0.99
    tau: 0.005           # target-network soft update
    batch_size: 256      # per minibatch; half demos, half online (symmetric sampling)
    utd_ratio: 5         # critic updates per env step
    num_qs: 10           # critic ensemble size (LayerNorm critics)
    num_min_qs: 2        # members drawn without replacement for the min in the TD target (RLPD's sparse-reward
                         # AntMaze setting is 1: with 0/1 rewards the min over a pair compounds into a negative bias)
    critic_layer_norm: true
    init_temperature: 1.0
    target_entropy: null # null: -|A| / 2
    backup_entropy: false  # entropy bonus in the TD target; off for sparse 0/1 rewards (true Q in [0, 1])
    target_clip: [0.0, 1.0]  # TD targets clipped to this range: the returns the sparse 0/1 terminal reward
                             # allows (with backup_entropy off); keeps the critic from drifting out of it; null: off
    bc_weight: 0.0       # weight of a behaviour-cloning term (squared error to the demo actions, on the demo half
                         # of the actor's minibatch) added to the actor loss; 0: RLPD as published
    bc_decay_steps: 0    # actor updates over which that weight decays linearly to 0 (0: it stays constant)
    bc_spread: false     # with that term, also fit the policy's log-std on the demo half to the demos' spread
                         # (the warm start's likelihood, the mean held fixed): keeps exploration noise at their scale
    log_std_max: 2.0     # cap of the policy's pre-tanh log-std (RLPD's); lower bounds the exploration noise
    bc_rows: demos       # the rows that BC term covers: demos (the demo half) or batch (also the online half,
                         # toward the actions executed then: keeps the actor near actions the critic has seen)

humans:                  # when and how people take over: intervention data, gating models, fitting (Section 4)
  tasks: null            # tasks whose intervention data are analysed (Table 1, Fig. 2, Fig. 4); null: every task in `tasks`
  data:                  # the intervention data the analyses read
    source: panel        # panel: the synthetic human panel (the embedded default; the paper's human data are not released);
                         # file: the per-task files below
    files:               # per task: our Parquet/CSV schema (README, "Intervention data") or a robomimic/Sirius HITL HDF5
      lift: null
      can: null
      square: null
    participant: null    # participant label for the rows of an imported HDF5 (null: "imported")
  recompute_data: false  # false: where the repository ships the signals tables (shipped/<scale>/humans/), use them
  parameters: fitted     # the gate parameters of simulated humans in runs: fitted (humans/fitted.json, from the data)
                         # or config (the `gates` block below, e.g. the paper's Table 4); takeover lengths always
                         # come from the data (fitted.json)
  gates:                 # each gating model's parameters when `parameters: config` (and its defaults in the code)
    stagnation: {k: 9, delta: -0.158, alpha: 0.599, beta: 0.0}  # the paper's fit (Table 4); beta is not given there
    perfect_expert: {k: 9, delta: -0.158, alpha: 0.599, beta: 0.0}  # stagnation timing, pi* correcting
    q_value: {threshold: 0.1, flip: 0.0}           # Q*(s,pi*(s)) - Q*(s,a_pi) > threshold (RLIF)
    action_diff: {threshold: 0.5, alpha: 1.0, beta: 0.0}  # ||a_pi - pi*(s)|| > threshold
    random: {rate: 0.02}                           # per-step takeover probability
    boltzmann: {cost: 0.05, temperature: 0.02}     # sigmoid((Q*(s,pi*(s)) - Q*(s,a_pi) - cost) / temperature)
    probit: {c: 0.05, sigma: 0.05}                 # Phi((Q*(s,pi_h(s)) - Q*(s,a_pi) - c) / sigma)
  action_noise: 0.0      # std of Gaussian noise on a simulated human's corrective actions (pi_h or pi*)
  panel:                 # the synthetic panel (src/steerbench/humans/panel.py): simulated participants, not people
    participants: 4      # the paper's study had four
    seed: 0              # draws each participant's traits and seeds their episodes
    stages: 6            # learning stages (expert checkpoints, spread over the curve) each participant supervises
    episodes_per_stage: 3
    fixed_init: true     # fixed initial poses, as in the study
    max_steps: null      # cap on episode length; null: the task's horizon
    operator: pi_h       # the corrective policy behind the simulated SpaceMouse: pi_h or pi_star
    stochastic_learner: true  # the supervised learner samples its actions, as while training
    population:          # each trait drawn uniformly from [low, high] per participant
      reaction_delay: [2, 6]          # steps between seeing and acting
      perception_noise: [0.005, 0.02]  # std of the noise on perceived progress (0-1 scale)
      perception_smoothing: [0.3, 0.8]  # weight of the newest glimpse (1: no lag)
      patience: [15, 40]              # steps without visible improvement before taking over
      min_improvement: [0.01, 0.03]   # gain that counts as improvement
      drop_tolerance: [0.1, 0.2]      # a perceived drop this large triggers a takeover at once
      lapse_rate: [0.0, 0.03]         # per-step probability of looking away
      lapse_steps: [5, 15]            # length of a lapse
      hold_min: [4, 10]               # shortest correction, steps
      hold_max: [20, 45]              # longest correction, steps
      handback_gain: [0.08, 0.25]     # perceived progress a correction must add before handing back
      operator_noise: [0.05, 0.2]     # std of the hand's noise, action units
      saturation: [0.6, 1.0]          # per-axis limit of the device
      device_smoothing: [0.2, 0.6]    # weight of the previous command (inertia)
      style_prob: [0.0, 0.5]          # chance per takeover of steering to its own solution (Section 4.3)
      style_offset: [0.2, 0.5]        # how hard, action units
  fit:                   # fitting the gates to the data (Table 1, Appendix B.2.3)
    onset_tolerance: 5   # steps within which a predicted takeover counts as matching an onset
    segment_quantile: 0.75  # simulated takeovers draw lengths from the bottom 75 % of the observed ones (B.2.2)
    gates: null          # the gates fitted and listed in Table 1; null: every registered gate (humans/gates/) but
                         # those timed by another's fit (perfect_expert), in registration order; or a list of names
    grids: {}            # {gate: {shape parameter: [values]}} to replace a gate's default grid (see its module)
  collect:               # live collection from a person (rule collect_interventions; not in `all`)
    device: keyboard     # keyboard | spacemouse (robosuite's drivers: pynput; spacemouse also hidapi)
    episodes: 5          # episodes per participant; initial poses are fixed (the paper's protocol)

runs:                    # the learning algorithms against simulated humans (rule run; Fig. 5)
  grid:                  # which runs the DAG makes: the union of these blocks, each a product of its lists
    - tasks: null        # null: every task in `tasks`
      algorithms: [steer, steer_no_decay, hil, hg_dagger, rlif]  # Fig. 5's five
      humans: [stagnation]   # human models: a gate name, perfect_expert, a stagnation candidate
                             # (stagnation_long, _recall, _table4, _rates: figures/human_candidates.md), or panel
      seeds: [0, 1, 2]
  total_steps:           # env steps per run, per task (the paper: about 40k in simulation)
    lift: 40000
    can: 40000
    square: 40000
  start_training: 1000   # env steps before the first update (the demos fill the offline half meanwhile)
  eval_every: 2000       # env steps between evaluations of the policy alone (and at step 0); or one per task
  eval_episodes: 20      # seeded evaluation episodes per evaluation (episode j resets with eval_seed + j)
  eval_seed: 300000      # apart from the experts' evaluation (100000..) and test (200000..) seeds
  replay_capacity: 1000000  # Table 4: 1e6
  rate_window: 1000      # env steps over which metrics.csv's intervention_rate is measured
  log_every: 1000        # env steps between progress lines
  threads: 1             # cores per run job (pinned); 1 lets `--cores 2` run two side by side
  sac:                   # the RL core of the SAC-based learners: steer, hil, rlif, pvp (RLPD); Table 4
    hidden_dims: [256, 256, 256]
    actor_lr: 3.0e-4
    critic_lr: 3.0e-4
    temperature_lr: 3.0e-4
    discount: 0.99
    tau: 0.005
    batch_size: 256      # half demos (the offline half), half replay
    utd_ratio: 5
    num_qs: 10
    num_min_qs: 2
    critic_layer_norm: true
    init_temperature: 1.0
    target_entropy: null
    backup_entropy: false
    target_clip: [0.0, 1.0]  # the task reward's return range; RLIF widens it to its own (algorithms/rlif.py)
    bc_weight: 0.0       # no BC on the demos: what a learner imitates is each algorithm's own business
    bc_decay_steps: 0
    bc_spread: false
    log_std_max: 2.0
    bc_rows: demos
  bc:                    # the behaviour-cloning learner of hg_dagger, iwr and sirius (same actor network as SAC's)
    hidden_dims: [256, 256, 256]
    lr: 3.0e-4
    batch_size: 256

algorithms:              # each algorithm's own settings (src/steerbench/algorithms/<module>.py says what they mean)
  steer:
    lambda_0: 1.0        # initial weight of each intervention pair (Table 4)
    decay: {lift: 5.0e-4, can: 1.0e-4, square: 1.0e-4}  # epsilon per actor update (Table 4; Square: Can's, see steer.py)
    human_transitions_to_replay: false  # Algorithm 2: the critic's D_pi holds the policy's own transitions only
  steer_no_decay:
    lambda_0: 1.0
    decay: 0.0           # the ablation: a constant weight
    human_transitions_to_replay: false
  hil:
    interventions_to_offline: true  # HIL-SERL: interventions also join the demo half of each minibatch
    human_transitions_to_replay: true  # HIL-SERL and Algorithm 1 (false only to diagnose: docs/diagnosis.md)
  hg_dagger:
    with_demos: true
    updates_per_step: 1  # behaviour-cloning gradient steps per env step
  hg_dagger_no_offline:
    with_demos: false
    updates_per_step: 1
  rlif:                  # as the original (pd-perry/RLIF): docs/runs.md
    task_reward: false   # reward: -1 on the learner's transition that led to a takeover, 0 elsewhere
    penalty: -1.0
    interventions_to_offline: false  # the original keeps one buffer; true: HIL-SERL's copy into the offline half
    human_transitions_to_replay: true  # as HIL's: the human's steps in the replay buffer too
  rlif_task_reward:
    task_reward: true    # the task reward plus the intervention penalty
    penalty: -1.0
    interventions_to_offline: false
    human_transitions_to_replay: true
  pvp:                   # reward-free proxy values: Q(s, a_h) -> +1, Q(s, a_novice) -> -1, TD with reward 0
    proxy_weight: 1.0    # beside the TD term (the original's balance)
    demos_as_human: true # the demos join the human buffer (their +1 target only)
    intervention_start_stop_td: true  # no TD on a takeover's first transition (the original's default)
  iwr:                   # behaviour cloning on all data, interventions re-weighted
    intervention_share: 0.5  # the original: half the sampling mass
    updates_per_step: 1
    with_demos: true
    robot_samples: successful  # the learner's own steps of successful episodes only (the originals' data); or all
  sirius:                # weighted BC over demo / intervention / pre-intervention / robot samples
    intervention_share: 0.5
    pre_intervention_steps: 15   # learner steps before an onset relabelled pre-intervention (0.75 s at 20 Hz)
    pre_intervention_weight: 0.0 # relative to a robot sample: not imitated
    memory_size: null    # FIFO bound on the deployment samples; null: keep all
    updates_per_step: 1
    with_demos: true
    robot_samples: successful  # as IWR

resources:               # what each job asks a cluster for (Snakemake's standard resources; a local run ignores
                         # them): runtime in minutes, mem_mb in MiB, either one value or one per task; cpus_per_task
                         # is the rule's threads.  GPUs: the gpu profile asks for one for `expert` and `run` only.
                         # Each scale sets its own, from measured run times with a margin (README, "On a cluster").
  demos: {runtime: 60, mem_mb: 4000}
  expert: {runtime: 1440, mem_mb: 16000}
  panel: {runtime: 120, mem_mb: 8000}
  human_signals: {runtime: 60, mem_mb: 8000}
  fit_humans: {runtime: 60, mem_mb: 4000}
  run: {runtime: 1440, mem_mb: 16000}
  figures: {runtime: 30, mem_mb: 4000}   # every figure and table rule, and the experts' learning curves

figures:
  scale: lite            # the reproduction under figures/: the scale whose results ship with the repository

scales:
  smoke:
    resources:           # the whole smoke DAG takes under 5 min on 2 cores
      demos: {runtime: 10, mem_mb: 4000}
      expert: {runtime: 10, mem_mb: 4000}
      panel: {runtime: 10, mem_mb: 4000}
      human_signals: {runtime: 10, mem_mb: 4000}
      fit_humans: {runtime: 10, mem_mb: 4000}
      run: {runtime: 10, mem_mb: 4000}
      figures: {runtime: 10, mem_mb: 4000}
    demos:
      n_episodes: 3
    experts:
      total_steps: {lift: 300, can: 300, square: 300}
      start_training: 100
      eval_every: 150
      eval_episodes: 2
      test_episodes: 3
      bc_warmstart_steps: 20
      log_every: 100
      replay_capacity: 10000
      sac: {hidden_dims: [64, 64], batch_size: 32, utd_ratio: 1, num_qs: 2}
    humans:
      panel: {participants: 2, stages: 2, episodes_per_stage: 1, max_steps: 80}
    runs:
      grid:              # small but complete: every algorithm, every human model, every figure (31 runs)
        - tasks: [lift]   # every algorithm with the default human (Figs. 3, 5, 7, 10, 14, 15, headline, Table 4)
          algorithms: [steer, steer_no_decay, hil, hg_dagger, hg_dagger_no_offline, rlif, rlif_task_reward,
                       pvp, iwr, sirius]
          humans: [stagnation]
          seeds: [0]
        - tasks: [lift]   # STEER against every other human model (Figs. 11, 13, 16)
          algorithms: [steer]
          humans: [perfect_expert, q_value, action_diff, random, boltzmann, probit, panel,
                   stagnation_long, stagnation_recall, stagnation_table4, stagnation_rates]
          seeds: [0]
        - tasks: [lift]   # the panel live with the other learner kinds (Figs. 6, 18; Table 3's reference)
          algorithms: [pvp, iwr, sirius, hg_dagger, hg_dagger_no_offline]
          humans: [panel]
          seeds: [0]
        - tasks: [lift]   # a gating model with four algorithms, so Table 3 and Fig. 12 rank them
          algorithms: [pvp, iwr, sirius]
          humans: [random]
          seeds: [0]
        - tasks: [lift]   # Fig. 19's RLIF variants with the perfect expert
          algorithms: [rlif, rlif_task_reward]
          humans: [perfect_expert]
          seeds: [0]
      total_steps: {lift: 120, can: 120, square: 120}
      start_training: 40
      eval_every: 60
      eval_episodes: 1
      log_every: 60
      replay_capacity: 1000
      sac: {hidden_dims: [32, 32], batch_size: 16, utd_ratio: 1, num_qs: 2}
      bc: {hidden_dims: [32, 32], batch_size: 16}
  lite:                  # the recipe chosen by experiment (docs/expert_recipes.md); experts ship in experts/lite/
    resources:           # about twice the run times measured on one core (README, "On a cluster")
      demos: {runtime: {lift: 10, can: 20, square: 30}, mem_mb: 4000}      # 25 / 100 / 200 demos at 1-1.6 s each
      expert: {runtime: {lift: 30, can: 120, square: 420}, mem_mb: 8000}   # measured 12 min (Lift), 60 min (Can),
                         # about 3.5 h (Square, R14: 110 min of training, 76 of distillation, 25 of selection and test)
      panel: {runtime: 60, mem_mb: 8000}
      human_signals: {runtime: 30, mem_mb: 8000}
      fit_humans: {runtime: 10, mem_mb: 4000}   # under a minute
      run: {runtime: {lift: 75, can: 150, square: 180}, mem_mb: 8000}  # about twice the longest in the lite grid:
                         # PVP 37 min on Lift, 61 min on Can, one core beside another job (docs/grid_plan.md)
      figures: {runtime: 10, mem_mb: 4000}
    env:
      action_mode: {lift: position, can: position, square: osc_pose}  # Square must turn the nut: 7-D (osc_yaw, 5-D,
                         # did not help behaviour cloning: docs/expert_recipes.md)
      placement:         # Square's nut within +-45 degrees of robosuite's zero yaw, not the full turn (docs/expert_recipes.md)
        square: {yaw_range: [-0.7853982, 0.7853982]}
    demos:
      n_episodes: {lift: 25, can: 100, square: 200}  # scripted demos are free; BC on Can needs the 100, Square 200
    experts:
      total_steps: {lift: 15000, can: 45000, square: 50000}
      eval_every: 5000
      rise_eval_every: 1000  # evaluate densely through the rise, so pi_h near 60 % exists
      rise_from: 0.1
      eval_episodes: 50
      sac: {utd_ratio: 2, init_temperature: 0.01, num_qs: 2, num_min_qs: 2, bc_weight: 1.0}
      by_task:
        lift: {rise_eval_every: 250, rise_from: 0.05}  # Lift goes from 0 to 90 % within 2.5k steps
        can: {bc_warmstart_steps: 2000}
        square: {bc_warmstart_steps: 30000, critic_warmup_steps: 10000, rise_eval_every: 2500,
                 pi_h_select_episodes: 100, distill: {teachers: 3, dagger_rounds: 2},
                 sac: {init_temperature: 1.0e-12, temperature_lr: 1.0e-12, bc_weight: 5.0, bc_rows: batch,
                       bc_spread: true, target_entropy: -14.0, log_std_max: -2.3}}
                         # R10 (docs/expert_recipes.md): a 30k-step BC warm start, 10k critic-only steps, BC weight 5
                         # over the whole actor batch, no entropy term; its checkpoints fail on different initial
                         # states, so the best 3 are distilled into one actor (2 DAgger rounds), and pi_h is chosen
                         # on 150 episodes. A Square evaluation costs 2-3 min: a rise every 2500 steps, not 1000
    humans:
      tasks: [lift, can]   # the tasks whose panel data fit the gates; not Square (its expert shipped later): the fit is
                         # pooled over these tasks, so adding it would change the human of every shipped run
                         # (docs/grid_plan.md)
      panel: {episodes_per_stage: 6}  # 4 x 6 x 6 = 144 episodes per task: gate differences are small, so more data
    runs:                # Figs. 5, 7 and 10 and the headline on three tasks, CPU-sized (docs/grid_plan.md);
                         # results ship in shipped/lite/runs/
      grid:
        - tasks: [lift]   # Fig. 5's five and Fig. 10's other three
          algorithms: [steer, steer_no_decay, hil, hg_dagger, rlif, pvp, iwr, sirius]
          humans: [stagnation]
          seeds: [0, 1, 2, 3, 4]
        - tasks: [can, square]
          algorithms: [steer, steer_no_decay, hil, hg_dagger, rlif, pvp, iwr, sirius]
          humans: [stagnation]
          seeds: [0, 1, 2]
        # The human-model figures' block (Figs. 6, 11-13, 16, 18, 19, Table 3; docs/grid_plan.md), run after
        # the three-task grid above, in this order:
        - tasks: [lift]   # Fig. 11 and Table 3: Fig. 11's four under every gating model and the panel
          algorithms: [steer, steer_no_decay, hg_dagger, hil]
          humans: [panel, q_value, action_diff, random, boltzmann, probit]
          seeds: [0, 1, 2]
        - tasks: [lift]   # Fig. 6 and the reference ranking of Table 3 / Fig. 12: the other four under the panel
          algorithms: [rlif, pvp, iwr, sirius]
          humans: [panel]
          seeds: [0, 1, 2]
        - tasks: [lift]   # Fig. 13: every algorithm with the perfect expert
          algorithms: [steer, steer_no_decay, hil, hg_dagger, rlif, pvp, iwr, sirius]
          humans: [perfect_expert]
          seeds: [0, 1, 2]
        - tasks: [lift]   # Fig. 18: HG-DAgger without the demos, the panel and the default human
          algorithms: [hg_dagger_no_offline]
          humans: [panel, stagnation]
          seeds: [0, 1, 2]
        - tasks: [lift, can]   # Fig. 19: RLIF with the task reward, perfect expert (Can's RLIF and STEER too)
          algorithms: [rlif_task_reward]
          humans: [perfect_expert]
          seeds: [0, 1, 2]
        - tasks: [lift]   # Table 3's sensitivity to how the stagnation human was fitted: Fig. 11's four under
          algorithms: [steer, steer_no_decay, hg_dagger, hil]  # the parametrisation fitted to the per-stage
          humans: [stagnation_rates]                           # onset rates (docs/humans.md, "Online")
          seeds: [0, 1, 2]
        - tasks: [can]
          algorithms: [steer, rlif]
          humans: [perfect_expert]
          seeds: [0, 1, 2]
      total_steps: {lift: 20000, can: 30000, square: 30000}  # the three-task grid's lite budgets
      eval_every: {lift: 2000, can: 3000, square: 3000}  # 11 points per curve; evaluation at most 17 % (Lift)
                         # and 32 % (Can, every episode to the horizon) of a SAC run (docs/benchmarks/evaluation_cost.md)
      sac: {utd_ratio: 2, num_qs: 2, init_temperature: 0.01}  # the lite experts' CPU-friendly core
  paper:
    demos:
      n_episodes: 25

$schema: "https://json-schema.org/draft/2020-12/schema"
title: steerbench config.yaml
description: >
  The pipeline configuration.  Top-level blocks hold defaults; each entry of
  `scales` overrides some of them.  Unknown keys are refused everywhere, so a
  typo fails before any job runs.
type: object
additionalProperties: false
required: [scale, tasks, retrain_experts, expert_threads, env, demos, experts, humans, runs, algorithms, figures, scales]

$defs:
  task_name:
    type: string
    enum: [lift, can, square]
  action_mode:
    type: string
    enum: [osc_pose, position, osc_yaw]
  range:
    description: "[low, high] with low <= high (checked by the code), or null for robosuite's own range"
    oneOf:
      - {type: "null"}
      - {type: array, items: {type: number}, minItems: 2, maxItems: 2}
  placement:
    description: one task's initial placement ranges of its object, or null for robosuite's
    oneOf:
      - {type: "null"}
      - type: object
        additionalProperties: false
        properties:
          x_range: {$ref: "#/$defs/range"}
          y_range: {$ref: "#/$defs/range"}
          yaw_range: {$ref: "#/$defs/range"}
  per_task_horizon:
    type: object
    additionalProperties: false
    properties:
      lift: {type: integer, minimum: 1}
      can: {type: integer, minimum: 1}
      square: {type: integer, minimum: 1}
  env:
    type: object
    additionalProperties: false
    properties:
      action_mode:
        description: one action mode for every task, or one per task
        oneOf:
          - {$ref: "#/$defs/action_mode"}
          - type: object
            additionalProperties: false
            properties:
              lift: {$ref: "#/$defs/action_mode"}
              can: {$ref: "#/$defs/action_mode"}
              square: {$ref: "#/$defs/action_mode"}
      randomize_init: {type: boolean}
      fixed_init_seed: {type: integer, minimum: 0}
      control_freq: {type: integer, minimum: 1}
      horizon: {$ref: "#/$defs/per_task_horizon"}
      placement:
        description: per task (a placement is itself a mapping, so always per task)
        type: [object, "null"]
        additionalProperties: false
        properties:
          lift: {$ref: "#/$defs/placement"}
          can: {$ref: "#/$defs/placement"}
          square: {$ref: "#/$defs/placement"}
  noise:
    type: object
    additionalProperties: false
    properties:
      action_std: {type: number, minimum: 0}
      wrong_mode_prob: {type: number, minimum: 0, maximum: 1}
      wrong_mode_steps: {type: integer, minimum: 1}
  demo_file:
    type: [string, "null"]
    description: path to a robomimic low_dim HDF5, or null for scripted demonstrations
  demos:
    type: object
    additionalProperties: false
    properties:
      n_episodes:
        description: successful episodes per task, one number for all or one per task
        oneOf:
          - {type: integer, minimum: 1}
          - {$ref: "#/$defs/per_task_steps"}
      seed: {type: integer, minimum: 0}
      max_attempts: {type: integer, minimum: 0}
      noise: {$ref: "#/$defs/noise"}
      files:
        type: object
        additionalProperties: false
        properties:
          lift: {$ref: "#/$defs/demo_file"}
          can: {$ref: "#/$defs/demo_file"}
          square: {$ref: "#/$defs/demo_file"}
      by_task:
        description: per-task overrides of seed, max_attempts and noise, merged key by key
        type: [object, "null"]
        additionalProperties: false
        properties:
          lift: {$ref: "#/$defs/demo_overrides"}
          can: {$ref: "#/$defs/demo_overrides"}
          square: {$ref: "#/$defs/demo_overrides"}
  demo_overrides:
    type: [object, "null"]
    additionalProperties: false
    properties:
      seed: {type: integer, minimum: 0}
      max_attempts: {type: integer, minimum: 0}
      noise: {$ref: "#/$defs/noise"}
  per_task_steps:
    type: object
    additionalProperties: false
    properties:
      lift: {type: integer, minimum: 1}
      can: {type: integer, minimum: 1}
      square: {type: integer, minimum: 1}
  sac:
    type: object
    additionalProperties: false
    properties:
      hidden_dims: {type: array, items: {type: integer, minimum: 1}, minItems: 1}
      actor_hidden_dims:
        description: the actor's own MLP widths, or null for hidden_dims
        oneOf:
          - {type: "null"}
          - {type: array, items: {type: integer, minimum: 1}, minItems: 1}
      actor_lr: {type: number, exclusiveMinimum: 0}
      critic_lr: {type: number, exclusiveMinimum: 0}
      temperature_lr: {type: number, exclusiveMinimum: 0}
      discount: {type: number, minimum: 0, maximum: 1}
      tau: {type: number, minimum: 0, maximum: 1}
      batch_size: {type: integer, minimum: 2}
      utd_ratio: {type: integer, minimum: 1}
      num_qs: {type: integer, minimum: 1}
      num_min_qs: {type: integer, minimum: 1}
      critic_layer_norm: {type: boolean}
      init_temperature: {type: number, exclusiveMinimum: 0}
      target_entropy: {type: [number, "null"]}
      backup_entropy: {type: boolean}
      bc_weight: {type: number, minimum: 0}
      bc_decay_steps: {type: integer, minimum: 0}
      bc_spread: {type: boolean}
      log_std_max: {type: number, exclusiveMinimum: -20, maximum: 2}
      bc_rows: {enum: [demos, batch]}
      target_clip:
        description: "[low, high] range of the TD targets, or null for none"
        oneOf:
          - {type: "null"}
          - {type: array, items: {type: number}, minItems: 2, maxItems: 2}
  experts:
    type: object
    additionalProperties: false
    properties:
      total_steps: {$ref: "#/$defs/per_task_steps"}
      random_steps: {type: integer, minimum: 0}
      start_training: {type: integer, minimum: 0}
      eval_every: {type: integer, minimum: 1}
      eval_episodes: {type: integer, minimum: 1}
      eval_seed: {type: integer, minimum: 0}
      rise_eval_every: {type: [integer, "null"], minimum: 1}
      rise_from: {type: number, minimum: 0, maximum: 1}
      test_episodes: {type: integer, minimum: 1}
      test_seed: {type: integer, minimum: 0}
      replay_capacity: {type: integer, minimum: 1}
      bc_warmstart_steps: {type: integer, minimum: 0}
      bc_lr: {type: number, exclusiveMinimum: 0}
      bc_select_every: {type: integer, minimum: 0}
      bc_select_episodes: {type: integer, minimum: 1}
      bc_select_seed: {type: integer, minimum: 0}
      critic_warmup_steps: {type: integer, minimum: 0}
      pi_h_select_episodes: {type: integer, minimum: 0}
      pi_h_select_seed: {type: integer, minimum: 0}
      distill:
        description: after training, one actor distilled from the best checkpoints (experts/distill.py)
        type: object
        additionalProperties: false
        properties:
          teachers: {type: integer, minimum: 0}
          episodes: {type: integer, minimum: 1}
          seed: {type: integer, minimum: 0}
          bc_steps: {type: integer, minimum: 1}
          dagger_rounds: {type: integer, minimum: 0}
          dagger_bc_steps: {type: integer, minimum: 1}
      log_every: {type: integer, minimum: 1}
      seed: {type: integer, minimum: 0}
      sac: {$ref: "#/$defs/sac"}
      by_task:
        description: per-task overrides of any of these settings (total_steps excepted), merged key by key
        type: [object, "null"]
        additionalProperties: false
        properties:
          lift: {$ref: "#/$defs/expert_overrides"}
          can: {$ref: "#/$defs/expert_overrides"}
          square: {$ref: "#/$defs/expert_overrides"}
  expert_overrides:
    allOf:
      - {$ref: "#/$defs/experts"}
      - not: {required: [total_steps]}
      - not: {required: [by_task]}
  humans:
    type: object
    additionalProperties: false
    properties:
      tasks:
        oneOf:
          - {type: "null"}
          - {$ref: "#/properties/tasks"}
      data:
        type: object
        additionalProperties: false
        properties:
          source: {type: string, enum: [panel, file]}
          files:
            type: object
            additionalProperties: false
            properties:
              lift: {type: [string, "null"]}
              can: {type: [string, "null"]}
              square: {type: [string, "null"]}
          participant: {type: [string, "null"]}
      recompute_data: {type: boolean}
      parameters: {type: string, enum: [fitted, config]}
      gates:
        type: object
        description: registered gate -> its parameters (the fields of its dataclass)
        additionalProperties: {type: object}
      action_noise: {type: number, minimum: 0}
      panel:
        type: object
        additionalProperties: false
        properties:
          participants: {type: integer, minimum: 1}
          seed: {type: integer, minimum: 0}
          stages: {type: [integer, "null"], minimum: 1}
          episodes_per_stage: {type: integer, minimum: 1}
          fixed_init: {type: boolean}
          max_steps: {type: [integer, "null"], minimum: 1}
          operator: {type: string, enum: [pi_h, pi_star]}
          stochastic_learner: {type: boolean}
          population:
            type: object
            description: trait -> [low, high]; the traits are the fields of humans.panel.Participant
            additionalProperties: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
      fit:
        type: object
        additionalProperties: false
        properties:
          onset_tolerance: {type: integer, minimum: 0}
          segment_quantile: {type: number, exclusiveMinimum: 0, maximum: 1}
          gates: {type: [array, "null"], items: {type: string}, minItems: 1, uniqueItems: true}
          grids: {type: object}
      collect:
        type: object
        additionalProperties: false
        properties:
          device: {type: string, enum: [keyboard, spacemouse]}
          episodes: {type: integer, minimum: 1}
  # Names of registered algorithms and human models: the registries are the one list of them
  # (src/steerbench/algorithms/, src/steerbench/humans/); steerbench.settings_check checks every name
  # against them, and every block's values against the typed configs, before any job starts.
  algorithm_names:
    type: string
    pattern: "^[a-z][a-z0-9_]*$"
  human_models:
    type: string
    pattern: "^[a-z][a-z0-9_]*$"
  runs:
    type: object
    additionalProperties: false
    properties:
      grid:
        type: array
        minItems: 1
        items:
          type: object
          additionalProperties: false
          required: [algorithms, humans, seeds]
          properties:
            tasks: {oneOf: [{type: "null"}, {type: array, items: {$ref: "#/$defs/task_name"}, minItems: 1}]}
            algorithms: {type: array, items: {$ref: "#/$defs/algorithm_names"}, minItems: 1}
            humans: {type: array, items: {$ref: "#/$defs/human_models"}, minItems: 1}
            seeds: {type: array, items: {type: integer, minimum: 0}, minItems: 1}
      total_steps: {$ref: "#/$defs/per_task_steps"}
      start_training: {type: integer, minimum: 0}
      eval_every: {oneOf: [{type: integer, minimum: 1}, {$ref: "#/$defs/per_task_steps"}]}
      eval_episodes: {type: integer, minimum: 1}
      eval_seed: {type: integer, minimum: 0}
      replay_capacity: {type: integer, minimum: 1}
      rate_window: {type: integer, minimum: 1}
      log_every: {type: integer, minimum: 1}
      threads: {type: integer, minimum: 1}
      sac: {$ref: "#/$defs/sac"}
      bc:
        type: object
        additionalProperties: false
        properties:
          hidden_dims: {type: array, items: {type: integer, minimum: 1}, minItems: 1}
          lr: {type: number, exclusiveMinimum: 0}
          batch_size: {type: integer, minimum: 1}
          loss: {enum: [likelihood, robomimic_gaussian, squared_error]}
  algorithms:
    type: object
    description: registered algorithm -> its settings (the fields of its Config dataclass)
    additionalProperties: {type: object}
  job_resources:
    type: object
    additionalProperties: false
    properties:
      runtime: {oneOf: [{type: integer, minimum: 1}, {$ref: "#/$defs/per_task_steps"}]}
      mem_mb: {oneOf: [{type: integer, minimum: 1}, {$ref: "#/$defs/per_task_steps"}]}
  resources:
    type: object
    additionalProperties: false
    properties:
      demos: {$ref: "#/$defs/job_resources"}
      expert: {$ref: "#/$defs/job_resources"}
      panel: {$ref: "#/$defs/job_resources"}
      human_signals: {$ref: "#/$defs/job_resources"}
      fit_humans: {$ref: "#/$defs/job_resources"}
      run: {$ref: "#/$defs/job_resources"}
      figures: {$ref: "#/$defs/job_resources"}
  overrides:
    type: object
    additionalProperties: false
    properties:
      resources: {$ref: "#/$defs/resources"}
      tasks: {$ref: "#/properties/tasks"}
      retrain_experts: {$ref: "#/properties/retrain_experts"}
      expert_threads: {$ref: "#/properties/expert_threads"}
      env: {$ref: "#/$defs/env"}
      demos: {$ref: "#/$defs/demos"}
      experts: {$ref: "#/$defs/experts"}
      humans: {$ref: "#/$defs/humans"}
      runs: {$ref: "#/$defs/runs"}
      algorithms: {$ref: "#/$defs/algorithms"}

properties:
  scale:
    type: string
    enum: [smoke, lite, paper]
  tasks:
    type: array
    items: {$ref: "#/$defs/task_name"}
    minItems: 1
    uniqueItems: true
  retrain_experts: {type: boolean}
  expert_threads: {type: integer, minimum: 1}
  env:
    allOf:
      - {$ref: "#/$defs/env"}
      - required: [action_mode, randomize_init, fixed_init_seed, control_freq, horizon]
  demos:
    allOf:
      - {$ref: "#/$defs/demos"}
      - required: [n_episodes, seed, max_attempts, noise, files]
  experts:
    allOf:
      - {$ref: "#/$defs/experts"}
      - required: [total_steps, random_steps, start_training, eval_every, eval_episodes, eval_seed,
                   rise_eval_every, rise_from, test_episodes, test_seed, replay_capacity, bc_warmstart_steps, bc_lr, bc_select_every, bc_select_episodes, bc_select_seed,
                   critic_warmup_steps, pi_h_select_episodes, pi_h_select_seed, distill, log_every, seed, sac]
  humans:
    allOf:
      - {$ref: "#/$defs/humans"}
      - required: [tasks, data, recompute_data, parameters, gates, action_noise, panel, fit, collect]
  runs:
    allOf:
      - {$ref: "#/$defs/runs"}
      - required: [grid, total_steps, start_training, eval_every, eval_episodes, eval_seed, replay_capacity,
                   rate_window, log_every, threads, sac, bc]
  algorithms: {$ref: "#/$defs/algorithms"}
  resources:
    allOf:
      - {$ref: "#/$defs/resources"}
      - required: [demos, expert, panel, human_signals, fit_humans, run, figures]
  figures:
    type: object
    additionalProperties: false
    required: [scale]
    properties:
      scale: {type: string, enum: [smoke, lite, paper]}
  scales:
    type: object
    additionalProperties: false
    required: [smoke, lite, paper]
    properties:
      smoke: {$ref: "#/$defs/overrides"}
      lite: {$ref: "#/$defs/overrides"}
      paper: {$ref: "#/$defs/overrides"}

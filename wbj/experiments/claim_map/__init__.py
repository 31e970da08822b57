"""Which LittleDog makes the paper true? Every claim across the space of robots the paper may
have simulated (issue 17).

* :mod:`~.space` — the space: each unknown with its range and reason, mapped onto
  :func:`wbj.simulate`'s inputs (:func:`~.space.robot_inputs`).
* :mod:`~.kind`, :mod:`~.shared` — the study engine's ``"robot"`` kind: the runs of one robot
  share their preparation (``World.snapshot`` / ``restore``).
* :mod:`~.design` — the robots: a Morris design (SALib) over the space.
* :mod:`~.claims` — each claim of ``results/claims.csv`` (same ``claim_id``) decided per robot.
* :mod:`~.sensitivity` — Morris elementary effects of every measure and every claim.
* :mod:`~.identify` — CMA-ES search for the robot closest to the paper's Fig. 1, both readings.
* :mod:`~.report` — the spec's ``[report]``: ``robots.parquet``, ``claims.csv``,
  ``sensitivity.csv``, ``best_fit.json`` and figures 10-11.

``python -m wbj study studies/paper_robots.toml --store results/study`` runs it all.
"""

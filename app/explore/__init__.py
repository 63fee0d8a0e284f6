"""Exploring the design space: sweeps over a grid or a sample of parameters, and tuning by a black-box optimizer.

* :mod:`.space` — the axes of a sweep or a search (``--vary KEY=LO:HI:N``,
  ``KEY=a,b,c``, ``KEY=LO:HI``), checked against the planner's parameters,
  and the points of a grid or of a Sobol / random sample;
* :mod:`.rows` — one design planned (and, on request, simulated) into one
  table row: its parameters, every metric, its warnings count, its verdict;
* :mod:`.robot_bundle` — a robot folder packed for workers on other machines;
* :mod:`.runners` — where the rows are computed: a local process pool, or a
  Dask distributed cluster (``--cluster ADDRESS``);
* :mod:`.sweep` — a sweep run to its table, checkpointed as it goes
  (:mod:`.checkpoint`) and written whole at the end (:mod:`.table`);
* :mod:`.tune` — the Optuna search for the best design under constraints,
  written as a preset with its trade-off table;
* :mod:`.progress` — progress and time left, on a terminal or in a log.

Numbers come from :func:`gait_designer.planners.plan` (and the physics check
of :mod:`gait_designer.robots.simulation`); nothing here plans by itself.
"""

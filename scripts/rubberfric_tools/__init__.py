"""Shared plumbing of rubberfric's Python scripts (the study drivers in ``scripts/`` and the FEniCSx
reference in ``scripts/reference/``). Standard library only, so that any Python ≥ 3.11 imports it.

Modules, bottom-up:

* :mod:`rubberfric_tools.runner` — where the ``rubberfric`` binary is, the environment and MPI
  prefix to run it (and the reference) with;
* :mod:`rubberfric_tools.scene_io` — scene TOML files: read, dotted overrides, write; the scene as
  resolved by the binary (``rubberfric scene --resolve``), every default filled in;
* :mod:`rubberfric_tools.results` — a run's ``result.json`` and ``timeseries.csv``;
* :mod:`rubberfric_tools.kept_runs` — runs kept under a report's folder (scene, log, result
  files, CPU time), read back instead of run again on request;
* :mod:`rubberfric_tools.theory` — the small-strain predictions of docs/theory.md §2–§5: E*(ω), the
  Westergaard full-contact pressure p*, the linear viscoelastic μ;
* :mod:`rubberfric_tools.richardson` — Richardson extrapolation with the observed order.

The package sits next to the scripts: a script in ``scripts/`` has its own directory on
``sys.path`` and imports it as ``rubberfric_tools``; the reference is the package
``scripts/reference`` started by ``scripts/reference-solve``; the unit tests run with
``/usr/bin/python3 -m unittest discover -s scripts/tests -t scripts``.
"""

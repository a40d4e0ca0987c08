"""Sweeps: many seeds and settings at once, each run exactly the ``rlplay train`` run.

``grid`` (what to run), ``store`` (the --out folder), ``jobs`` (what a worker does with a run),
``runner`` (the dispatch loop), ``stats`` (the summary), and two backends imported only when
used: ``local`` (a process pool) and ``ray_backend``.
"""

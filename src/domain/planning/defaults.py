"""The heuristics a day is planned with, defined once.

The CLI's defaults, :func:`~domain.planning.planner.plan_day`, the replans and
the adoption of a plan all use these.  ``balance`` rather than the engine's
unit-free default (``timelines.DEFAULT_RESOLVER_ORDER``): its load weight is a
minute in seconds, which is what a day of robots measures; it spreads the
requests over the robots and away from drained batteries.

``DAY_OPTIMISE``: seconds ``timelines plan`` (and the benchmark's
``timelines+opt``) spends lowering the first plan's travel.  Half a second
keeps the whole command on a paper-size day well under a second and brought
every one of six paper-size days within 1.14x of CP-SAT's travel after 10 s
(``benchmarks/quality.py``; the figures in benchmarks/README.md).
"""

DAY_FLAW_ORDER = "most-constrained"
DAY_RESOLVER_ORDER = "balance"
DAY_OPTIMISE = 0.5

"""The report's simulations as scenario files run on the series-elastic MuJoCo model (§2.6).

A scenario file (``tasks/*.yaml`` with a ``scenario:`` key) names a stack file, the
references over time and the simulation settings; :func:`run_scenario` runs it in every
mode it lists (with and without the centralised controller) and returns the metrics, and
``wbqp run FILE --out DIR`` writes them with the plots. Schema: ``docs/scenarios.md``.
"""

from .runner import ScenarioResult, load_scenario, run_scenario

__all__ = ["ScenarioResult", "load_scenario", "run_scenario"]

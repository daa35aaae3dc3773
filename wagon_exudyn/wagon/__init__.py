"""wagon: the detailed 19-body freight wagon in Exudyn.

- :mod:`.model`: :class:`DetailedWagon`, the co-simulation unit.
- :mod:`.parameters`: :class:`WagonParameters` and the named set :func:`freight_wagon`.
- :mod:`.forces`: the compiled force law of its generic element (contact, wedges, side bearers, the
  track-following frame, couplers); :mod:`.side_bearer`; :mod:`.step_start`: the start of each solver step.
- :mod:`.indices`: safety indices (Y/Q 2 m sliding mean, Nadal's limit, the derailment monitor).
- :mod:`.run`: the wagon alone on the track (``longtrain wagon``).
"""
from wagon_exudyn.lazy import lazy_exports

_NAMES = {
    "DetailedWagon": "wagon_exudyn.wagon.model",
    "WagonParameters": "wagon_exudyn.wagon.parameters",
    "freight_wagon": "wagon_exudyn.wagon.parameters",
    "nadal_limit": "wagon_exudyn.wagon.indices",
    "SlidingMean": "wagon_exudyn.wagon.indices",
    "run_wagon": "wagon_exudyn.wagon.run",
}
__all__ = sorted(_NAMES)
__getattr__, __dir__ = lazy_exports(__name__, _NAMES)

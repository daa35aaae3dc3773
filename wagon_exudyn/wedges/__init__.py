"""wedges: the friction wedges of a three-piece freight bogie (no Exudyn).

- :mod:`.parameters`: :class:`WedgeParameters` (the default :func:`barber_32_5t`) and the wedge's statics in
  closed form.
- :mod:`.detailed`: each wedge a body with compliant, frictional faces (:func:`simulate_detailed`): the physics
  reference.
- :mod:`.equivalent`: :class:`EquivalentWedge`, the stick-slip force element the detailed wagon uses, and its
  compiled kernels.
- :mod:`.characterisation`: both models driven through the same displacement (:func:`characterise`).
"""
from wagon_exudyn.lazy import lazy_exports

_NAMES = {
    "WedgeParameters": "wagon_exudyn.wedges.parameters",
    "barber_32_5t": "wagon_exudyn.wedges.parameters",
    "wedge_set": "wagon_exudyn.wedges.parameters",
    "simulate_detailed": "wagon_exudyn.wedges.detailed",
    "EquivalentWedge": "wagon_exudyn.wedges.equivalent",
    "characterise": "wagon_exudyn.wedges.characterisation",
}
__all__ = sorted(_NAMES)
__getattr__, __dir__ = lazy_exports(__name__, _NAMES)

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

_MODULES = {
    "wagon_exudyn.wedges.parameters": ("WedgeParameters", "barber_32_5t", "wedge_set"),
    "wagon_exudyn.wedges.detailed": ("simulate_detailed",),
    "wagon_exudyn.wedges.equivalent": ("EquivalentWedge",),
    "wagon_exudyn.wedges.characterisation": ("characterise",),
}
__getattr__, __dir__, __all__ = lazy_exports(__name__, _MODULES)

"""wheel_rail: the wheel-rail contact library (no Exudyn).

- :mod:`.profiles`, :mod:`.profile_formats`: S1002 and UIC60 generators; SIMPACK (.prw/.prr) and MiniProf files.
- :mod:`.geometry`: rigid contact of a wheelset on its rails along the trace line.
- :mod:`.contact`: :func:`wheelset_contact` and :class:`ContactTable`, the precomputed contact geometry over
  lateral displacement that the time loop reads.
- :mod:`.hertz`: Hertz's normal contact (ellipse semi-axes, stiffness).
- :mod:`.creep`: creep forces: Kalker's coefficients, Polach's method, FASTSIM.
- :mod:`.contact_kernel`: the compiled force law of the time loop (table lookup, Hertz, Polach, flange).
- :mod:`.conicity`: equivalent conicity (EN 15302).
- :mod:`.contact_cache`: the default table cached on disk; :mod:`.plots`: ``longtrain contact``.
"""
from wagon_exudyn.lazy import lazy_exports

_MODULES = {
    "wagon_exudyn.wheel_rail.profiles": ("Profile", "s1002", "uic60", "read_profile", "write_profile", "profile_by_name"),
    "wagon_exudyn.wheel_rail.contact": ("wheelset_contact", "ContactTable"),
    "wagon_exudyn.wheel_rail.conicity": ("equivalent_conicity",),
    "wagon_exudyn.wheel_rail.creep": ("kalker_coefficients", "polach", "fastsim"),
    "wagon_exudyn.wheel_rail.hertz": ("hertz_constants",),
    "wagon_exudyn.wheel_rail.contact_kernel": ("contact_forces",),
    "wagon_exudyn.wheel_rail.contact_cache": ("default_table",),
    "wagon_exudyn.wheel_rail.plots": ("plot_contact_pair",),
}
__getattr__, __dir__, __all__ = lazy_exports(__name__, _MODULES)

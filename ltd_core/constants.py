"""Physical constants and unit conversions shared by the whole framework, each defined once.

SI units are used inside; these are the few factors where the reference paper (or a user's input) speaks in
other units: tonnes in the Davis formula and the scenario files, km/h for speeds.
"""
from __future__ import annotations

#: Gravitational acceleration [m/s^2], the paper's g.
G = 9.81
#: Speed conversion: (km/h) per (m/s); ``v_kmh = v * KMH``, ``v = v_kmh / KMH``.
KMH = 3.6
#: Mass conversion: kg per tonne; ``m_t = m / TONNE``.
TONNE = 1000.0

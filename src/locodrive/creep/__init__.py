"""Wheel-rail creep-force (adhesion) characteristics and the adhesion damping they give the drive.

What it is: a pluggable adhesion law mu(s, v, N0) (:class:`CreepLaw`, any object with ``coefficient`` and
``slope``), Polach's (2005) speed-dependent law as the standard implementation (:class:`PolachLaw` on a
Hertz-scaled :class:`ContactPatch`, with the dry and wet parameter sets :data:`POLACH_DRY`,
:data:`POLACH_WET`), and the two quantities the drive model needs from any law: the adhesion maximum
(:func:`adhesion_maximum`) and the linearized adhesion damping of one wheel (:func:`adhesion_damping`).

Where the data come from: O. Polach, Wear 258 (2005) 992-1000, doi:10.1016/j.wear.2004.03.046, with its
parameter sets corroborated by Open Rails' ``PolachCalculator``; formulas and reference values as collected
in ``shared/research/parameters.md`` section 3 and ``shared/research/benchmarks.md`` section 9.

Who uses it: the drive's operating point (adhesion coefficient and torque at creepage s0 and speed v) and the
damped model, whose wheel coordinates get the linearized adhesion damping
``b = (d mu / d s)(s0) * N0 * r**2 / v`` -- eq. (18)-(21) of the paper with erratum 4 of
``shared/paper/NOTES.md``.  Beyond the adhesion maximum b < 0 (self-excitation); it is never clipped.
All quantities are SI (speeds in m/s).
"""

from .law import CreepLaw, adhesion_damping, adhesion_maximum
from .polach import POLACH_DRY, POLACH_WET, ContactPatch, PolachLaw, polach_dry, polach_wet

__all__ = [
    "POLACH_DRY",
    "POLACH_WET",
    "ContactPatch",
    "CreepLaw",
    "PolachLaw",
    "adhesion_damping",
    "adhesion_maximum",
    "polach_dry",
    "polach_wet",
]

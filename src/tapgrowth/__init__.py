"""tapgrowth: growth kinetics of a nanoprotuberance under an oscillating AFM tip.

Implements Aimé, Michel, Boisgard, Nony, Phys. Rev. B 59, 2407 (1999): the cycle-by-cycle map,
the continuous Kelvin-Voigt model with the exact residence time, the linearized solution of the
Appendix, and beyond.  SI units throughout the Python API.
"""

from __future__ import annotations

__version__ = "0.1.0"

from tapgrowth.errors import DataError, DomainError, MissingExtraError
from tapgrowth.params import Cantilever, Experiment, GrowthParameters, Polymer, Tip

__all__ = [
    "Cantilever",
    "DataError",
    "DomainError",
    "Experiment",
    "GrowthParameters",
    "MissingExtraError",
    "Polymer",
    "Tip",
    "__version__",
]

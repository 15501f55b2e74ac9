"""The paper's analytic model of the PAMINSA (DETC2005-84679, eqs. (9)-(21)), without Pinocchio.

:class:`PaperModel` evaluates the potential energy (11), the kinetic energy (12)-(14), the
holding efforts and the Lagrange inverse dynamics (15)-(21), printed or corrected
(docs/typos.md), vectorized over batches. The coefficients of Appendices 2-3 and the list of
typos live in :mod:`paminsa_pin.paper.coefficients`; the symbolic derivation (sympy, run only
by ``python -m paminsa_pin.paper.generate``) in :mod:`paminsa_pin.paper.generate`.
"""

from .model import LagrangeTerms, PaperModel

__all__ = ["LagrangeTerms", "PaperModel"]

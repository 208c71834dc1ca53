"""Figures of Thomsen & Fidlin (2008), used by the CLI, the tests and the docs.

Interim: :func:`reproduce_simulations` simulates the systems of Figs. 3, 6, 9 and 11 with the
parameters of their captions (simulation only, no analytical prediction yet).
"""

from .simulated import SIMULATED_FIGURES, Case, SimulatedFigure, reproduce_simulations

__all__ = ["SIMULATED_FIGURES", "Case", "SimulatedFigure", "reproduce_simulations"]

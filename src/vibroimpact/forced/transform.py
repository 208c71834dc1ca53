"""Forced standard form and resonances (moved: transform.forced, analysis.resonance)."""

from ..analysis.resonance import Resonance, first_order, resonances, resonances_at, slow_flow
from ..forms import A_sym, chi_sym, eps_sym, psi_sym
from ..model import forcing_frequency
from ..transform.forced import (
    C_sym,
    ForcedForm,
    S_sym,
    embedded_standard_form,
    forced_standard_form,
    nu_sym,
    r_sym,
)

__all__ = ["ForcedForm", "Resonance", "forced_standard_form", "forcing_frequency", "resonances",
           "resonances_at", "slow_flow", "embedded_standard_form", "first_order",
           "A_sym", "chi_sym", "psi_sym", "nu_sym", "r_sym", "eps_sym", "C_sym", "S_sym"]

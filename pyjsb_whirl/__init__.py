"""pyjsb_whirl: whirl flutter of a twin prop-rotor aircraft in JSBSim.

Physics core (no JSBSim): :mod:`params`, :mod:`aero`, :mod:`nacelle`, :mod:`flutter`.
"""
from .params import NacelleParams

__all__ = ["NacelleParams"]
__version__ = "0.1.0"

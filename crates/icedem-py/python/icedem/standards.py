"""Closed-form design-standard ice loads (``icedem standard``), each returning the dict that
``icedem standard METHOD --json`` prints: ``{"method", "terms": {symbol: value}, "total_N"}``.

Inputs are keyword arguments in SI units (m, Pa, kg/m³, m/s²), angles in degrees; an input a
method cannot use raises :class:`icedem.StandardError` naming the argument.
"""

from ._icedem import croasdale, iso_crushing, korzhavin, ralston

__all__ = ["iso_crushing", "korzhavin", "croasdale", "ralston"]

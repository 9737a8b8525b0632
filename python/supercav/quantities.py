"""Label, symbol, unit and meaning of every scenario key, metric and trajectory
column, from the engine's own tables (the same ones `supercav keys` prints).

    >>> from supercav.quantities import quantity, axis_label
    >>> quantity("actuator.bandwidth").unit
    'rad/s'
    >>> axis_label("vehicle.V")
    'forward speed $V$ [m/s]'
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cache

from . import _supercav


@dataclass(frozen=True)
class Quantity:
    """One named quantity: label (short words), symbol (mathtext, may be empty),
    unit ("1" dimensionless, "-" not a physical quantity) and a one-line meaning."""

    name: str
    label: str
    symbol: str
    unit: str
    meaning: str
    kind: str  # "key", "metric" or "column"

    def axis_label(self, unit: str | None = None, symbol: bool = True) -> str:
        """'actuator bandwidth $\\omega_a$ [rad/s]'; `unit` replaces the SI unit
        for scaled data (e.g. "mm" for metres times 1000)."""
        text = self.label
        if symbol and self.symbol:
            text += f" ${self.symbol}$"
        shown = unit or self.unit
        if shown not in ("1", "-"):
            text += f" [{_unit_text(shown)}]"
        return text


def _unit_text(unit: str) -> str:
    """m/s^2 -> m/s$^{2}$, so exponents render as superscripts."""
    return re.sub(r"\^(-?\d+)", r"$^{\1}$", unit)


@cache
def _table() -> dict[str, Quantity]:
    tables = _supercav.quantities()
    return {entry["name"]: Quantity(**entry, kind=kind)
            for kind, group in (("key", "keys"), ("metric", "metrics"), ("column", "columns"))
            for entry in tables[group]}


def quantity(name: str) -> Quantity | None:
    """The description of a scenario key, metric or trajectory column; None for other names."""
    return _table().get(name)


def axis_label(name: str, unit: str | None = None, symbol: bool = True) -> str:
    """An axis label with symbol and unit for any known name; the name itself otherwise."""
    q = quantity(name)
    return name if q is None else q.axis_label(unit, symbol)


def all_quantities() -> list[Quantity]:
    """Every entry: keys, then metrics, then trajectory columns, in engine order."""
    return list(_table().values())

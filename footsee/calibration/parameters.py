"""θ: the calibrated plantar-shape parameters, their uniform prior box, and θ applied to the shape."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import ValidationError
from ..synth.pad_params import DEFAULT_PLANTAR_REGIONS, PlantarRegion

__all__ = ["Parameter", "PARAMETERS", "PARAMETER_NAMES", "DEFAULT_THETA", "PRIOR_LOW", "PRIOR_HIGH",
           "LOG_PRIOR_DENSITY", "plantar_regions_for"]


def _region(name: str, regions=DEFAULT_PLANTAR_REGIONS) -> PlantarRegion:
    for r in regions:
        if r.name == name:
            return r
    raise ValidationError(f"calibration: the plantar shape has no region {name!r} "
                          f"(regions: {', '.join(r.name for r in regions)})")


def _midfoot(regions=DEFAULT_PLANTAR_REGIONS) -> PlantarRegion:
    mids = [r for r in regions if r.part == "midfoot"]
    if len(mids) != 1:
        raise ValidationError(f"calibration: expected one midfoot region, found {len(mids)}")
    return mids[0]


@dataclass(frozen=True)
class Parameter:
    """One calibrated parameter: its default (the simulator's), uniform prior box and meaning."""

    name: str
    default: float
    low: float
    high: float
    description: str

    def __post_init__(self) -> None:
        if not (self.low < self.default < self.high):
            raise ValidationError(f"Parameter {self.name}: need low < default < high, got "
                                  f"{self.low} < {self.default} < {self.high}")


#: θ: the calibrated parameters, defaults read from the simulator's plantar shape.
#: Prior boxes are uniform and wide around the defaults: plausible anatomy, not data.
PARAMETERS: tuple[Parameter, ...] = (
    Parameter("heel_scale", 1.0, 0.6, 1.4,
              "heel bump semi-axes relative to the default (half_length "
              f"{_region('heel').half_length:g} of the foot length, half_width {_region('heel').half_width:g} "
              "of its width); +-40 % spans small to large heel pads"),
    Parameter("forefoot_scale", 1.0, 0.6, 1.4,
              "semi-axes of the metatarsal-head bumps (every 'forefoot' region) relative to the defaults; "
              "+-40 %"),
    Parameter("midfoot_amplitude", _midfoot().amplitude, 0.02, 0.7,
              "relative peak of the lateral midfoot band (heel and central metatarsal heads 1.0): "
              "from a barely loaded arch (high arch) to 0.7 (flat foot)"),
    Parameter("midfoot_half_width", _midfoot().half_width, 0.08, 0.40,
              "half-width of the lateral midfoot band as a fraction of the foot width: from a "
              "narrow band (high arch) to most of the width (flat foot)"),
)

PARAMETER_NAMES = tuple(p.name for p in PARAMETERS)
#: The simulator's defaults as a θ vector.
DEFAULT_THETA = np.array([p.default for p in PARAMETERS])
#: The prior box's corners and the (normalised) log density inside it.
PRIOR_LOW = np.array([p.low for p in PARAMETERS])
PRIOR_HIGH = np.array([p.high for p in PARAMETERS])
LOG_PRIOR_DENSITY = -float(np.sum(np.log(PRIOR_HIGH - PRIOR_LOW)))


def plantar_regions_for(theta, regions: tuple[PlantarRegion, ...] = DEFAULT_PLANTAR_REGIONS
                        ) -> tuple[PlantarRegion, ...]:
    """The simulator's plantar regions with θ applied (see :data:`PARAMETERS`).

    >>> r = plantar_regions_for(DEFAULT_THETA)
    >>> r == DEFAULT_PLANTAR_REGIONS
    True
    """
    theta = np.asarray(theta, dtype=float)
    if theta.shape != (len(PARAMETERS),):
        raise ValidationError(f"plantar_regions_for: θ must have {len(PARAMETERS)} values "
                              f"({', '.join(PARAMETER_NAMES)}), got shape {theta.shape}")
    heel_scale, fore_scale, mid_amp, mid_hw = (float(t) for t in theta)
    mid_name = _midfoot(regions).name
    out = []
    for r in regions:
        if r.name == "heel":
            r = replace(r, half_length=r.half_length * heel_scale, half_width=r.half_width * heel_scale)
        elif r.part == "forefoot":
            r = replace(r, half_length=r.half_length * fore_scale, half_width=r.half_width * fore_scale)
        elif r.name == mid_name:
            r = replace(r, amplitude=mid_amp, half_width=mid_hw)
        out.append(r)
    return tuple(out)

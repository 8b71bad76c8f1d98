"""Run configuration: TOML files read into frozen, validated dataclasses.

:mod:`.checks` is the validation framework (one check object per kind of value); :mod:`.schema`, one
dataclass per TOML section (:class:`GearConfig` for ``[gear]``, ...) gathered in :class:`Config`;
:mod:`.loader`, the TOML reader and the ``--set`` overrides; :mod:`.examples`, the example configs
shipped as package data (``bevelsweep init`` writes them; ``default`` documents every key).  Every
name that the rest of the package and its users import is importable from here.

Nothing here imports numpy at import time, so that the command line starts fast; the [gear] checks
import :mod:`bevelsweep.gear.geometry` when a section is built.
"""

from ..errors import MISSING, ConfigError
from .loader import broadcast_keys, ignored_notes, load_config, loads_config, parse_override
from .schema import (DEFAULTS_SOURCE, MAX_GRID_POINTS, MAX_POINTS, NO_PLANE, OVERRIDE_SOURCE, PHYSICAL_PARAMETERS,
                     PHYSICAL_SWEEPABLE, SECTIONS, STATE_NAMES, SWEEP_CHOICES, SWEEPABLE, BasinsConfig, Config,
                     ContinuationConfig, GearConfig, InitialConfig, IntegrationConfig, LabelConfig, LyapunovConfig,
                     ModelConfig, OutputConfig, ParametersConfig, PhysicalConfig, PlaneConfig, SweepConfig,
                     dimensionless_axis, mapped_parameters, set_elsewhere, unused_keys)

__all__ = [
    "DEFAULTS_SOURCE", "MAX_GRID_POINTS", "MAX_POINTS", "MISSING", "NO_PLANE", "OVERRIDE_SOURCE",
    "PHYSICAL_PARAMETERS", "PHYSICAL_SWEEPABLE", "SECTIONS", "STATE_NAMES", "SWEEP_CHOICES", "SWEEPABLE",
    "BasinsConfig", "Config", "ConfigError", "ContinuationConfig", "GearConfig", "InitialConfig", "IntegrationConfig",
    "LabelConfig", "LyapunovConfig", "ModelConfig", "OutputConfig", "ParametersConfig", "PhysicalConfig",
    "PlaneConfig", "SweepConfig", "broadcast_keys", "dimensionless_axis", "ignored_notes", "load_config",
    "loads_config", "mapped_parameters", "parse_override", "set_elsewhere", "unused_keys",
]

"""The wind models of an assessment: one table of objects (seed sec. 2.1).

* ``steady``: u = const; a static equilibrium (where the vehicle model has one) or a ramped transient
  run to its steady state (eq. 10), whose settled, filtered unloading is the result;
* ``chinese_hat``: the quasi-steady gust of EN 14067-6 Annex I (constants are parameters), one run per
  running gear with the gust peak placed on it; the result is the maximum of the filtered unloading
  over time (after the ramp allowance) and running gears; the search runs on the mean wind speed and
  the result is reported as ``gust.reported_speed`` (peak or mean);
* ``stochastic``: EN 14067-6 Annex J: mean wind plus turbulence of one realisation (its phases fixed
  by the seed), one run; the critical mean wind speeds of the realisations are aggregated into their
  mean and confidence interval.

Every place that depends on the wind model asks its object here: the load histories of an
evaluation, how a run's unloading is read, the search bracket, the reported speed and its label, the
realisations, the yaw range the coefficient table must cover, whether the unsteady constants apply.

One module per wind model (``steady``, ``chinese_hat``, ``stochastic``), each a :class:`WindModel` subclass
(``base``); :data:`WIND_MODELS` is the one table of them, filled by :func:`register`. A new wind model is a module
with its subclass and one :func:`register` call (tests/assessment/settings/test_new_wind_model.py adds one in the
test file and runs a point with it).
"""
from assessment.settings.wind_models.base import (
    SETTLE_TOLERANCE, SETTLE_WINDOW_S, UNSTEADY_BLOCKS, AssessedInstant, PointContext, Run, WindModel,
    filtered_unloading, largest_filtered_unloading,
)
from assessment.settings.wind_models.chinese_hat import ChineseHat
from assessment.settings.wind_models.steady import Steady
from assessment.settings.wind_models.stochastic import Stochastic
from assessment.settings.wind_models.unsteady import UnsteadySettings

__all__ = ["SETTLE_TOLERANCE", "SETTLE_WINDOW_S", "UNSTEADY_BLOCKS", "AssessedInstant", "ChineseHat", "PointContext",
           "Run", "Steady", "Stochastic", "UnsteadySettings", "WIND_MODELS", "WindModel", "filtered_unloading",
           "largest_filtered_unloading", "register", "wind_model"]

WIND_MODELS: dict = {}
"""name -> wind model: the one list of the wind models."""


def register(model: WindModel) -> WindModel:
    """Add a wind model to :data:`WIND_MODELS` under its ``name`` (a name given twice is an error)."""
    if not model.name or model.name in WIND_MODELS:
        raise ValueError(f"wind model name {model.name!r}: empty or already registered")
    WIND_MODELS[model.name] = model
    return model


for _model in (Steady(), ChineseHat(), Stochastic()):
    register(_model)


def wind_model(name: str) -> WindModel:
    """The wind model of a name; the error lists the valid names."""
    try:
        return WIND_MODELS[name]
    except KeyError:
        raise ValueError(f"unknown wind model {name!r}; valid wind models are {sorted(WIND_MODELS)}") from None

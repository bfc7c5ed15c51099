"""Annex J statistics: seeds for N realisations, mean critical wind speed and its confidence interval.

EN 14067-6 Annex J (informative, as described by the seed sec. 5.2) asks for repeated stochastic runs
with different random phases and the mean critical wind speed with a confidence interval; its number
of realisations and its interval method are not available to the project, so both are parameters.

Reproducibility: all realisations derive from one base seed through ``numpy.random.SeedSequence``.
Realisation k uses the child with spawn key (k,), so its random numbers do not depend on how many
realisations are run (N = 20 and N = 80 share their first 20 realisations).

Default interval: Student-t on the mean, mean +- t_{N-1, (1+c)/2} s / sqrt(N), with s the sample
standard deviation (ddof = 1). It is exact for normally distributed critical wind speeds and
asymptotically right otherwise. Alternative: a bootstrap interval (scipy.stats.bootstrap, BCa) from a
passed, seeded generator.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

logger = logging.getLogger(__name__)


def realisation_seeds(base_seed: int, n: int) -> list[np.random.SeedSequence]:
    """Seed sequences of realisations 0..n-1, derived from one base seed.

    Parameters
    ----------
    base_seed : int
        The run's seed. [-]
    n : int
        Number of realisations. [-]

    Notes
    -----
    ``SeedSequence(base_seed).spawn(n)``: child k has spawn key (k,) and equals
    :func:`realisation_seed` (base_seed, k) for every n > k.
    """
    if n < 0:
        raise ValueError("the number of realisations must be non-negative")
    return np.random.SeedSequence(base_seed).spawn(n)


def realisation_seed(base_seed: int, index: int) -> np.random.SeedSequence:
    """Seed sequence of realisation ``index`` alone (same as ``realisation_seeds(...)[index]``)."""
    return np.random.SeedSequence(base_seed, spawn_key=(index,))


def realisation_generator(base_seed: int, index: int) -> np.random.Generator:
    """``numpy.random.Generator`` of realisation ``index`` (for a worker process)."""
    return np.random.default_rng(realisation_seed(base_seed, index))


@dataclass(frozen=True)
class MeanWithInterval:
    """Mean critical wind speed over realisations with its confidence interval.

    Attributes
    ----------
    mean_ms : float
        Sample mean. [m/s]
    ci_low_ms, ci_high_ms : float
        Confidence bounds. [m/s]
    std_ms : float
        Sample standard deviation (ddof = 1). [m/s]
    realisations : int
        N. [-]
    confidence : float
        Confidence level c. [-]
    method : str
        Interval method key. [-]
    """

    mean_ms: float
    ci_low_ms: float
    ci_high_ms: float
    std_ms: float
    realisations: int
    confidence: float
    method: str

    @property
    def half_width_ms(self) -> float:
        """Half the interval width [m/s]."""
        return (self.ci_high_ms - self.ci_low_ms) / 2.0


def _student_t(values, confidence, rng, n_resamples):
    n = values.size
    std = float(np.std(values, ddof=1))
    from scipy import stats  # scipy.stats is slow to import; only aggregation needs it
    half = stats.t.ppf(0.5 + confidence / 2.0, n - 1) * std / math.sqrt(n)
    mean = float(np.mean(values))
    return mean - half, mean + half


def _bootstrap(values, confidence, rng, n_resamples):
    if rng is None:
        raise ValueError("the bootstrap interval needs a seeded numpy.random.Generator (rng=...)")
    if np.ptp(values) == 0.0:
        return float(values[0]), float(values[0])
    from scipy import stats
    result = stats.bootstrap((values,), np.mean, confidence_level=confidence,
                             n_resamples=n_resamples, method="BCa", rng=rng)
    return float(result.confidence_interval.low), float(result.confidence_interval.high)


INTERVAL_METHODS = {"student_t": _student_t, "bootstrap": _bootstrap}
"""method key -> (values, confidence, rng, n_resamples) -> (low, high)."""


def mean_confidence_interval(critical_wind_speeds_ms: ArrayLike, confidence: float = 0.95,
                             method: str = "student_t", rng: np.random.Generator | None = None,
                             n_resamples: int = 9999) -> MeanWithInterval:
    """Mean critical wind speed over N realisations and its confidence interval.

    Parameters
    ----------
    critical_wind_speeds_ms : array_like
        Critical wind speed of each realisation, N >= 2. [m/s]
    confidence : float
        Confidence level c in (0, 1). [-]
    method : str
        ``"student_t"`` (default) or ``"bootstrap"``. [-]
    rng : numpy.random.Generator or None
        Required for the bootstrap. [-]
    n_resamples : int
        Bootstrap resamples. [-]

    Notes
    -----
    Student-t: mean +- t_{N-1,(1+c)/2} s / sqrt(N). Bootstrap: bias-corrected and accelerated
    percentile interval of the mean (Efron & Tibshirani 1993), via scipy.stats.bootstrap.

    References
    ----------
    EN 14067-6:2010 Annex J (mean and confidence interval requested; method not available).
    """
    values = np.asarray(critical_wind_speeds_ms, dtype=float).ravel()
    if method not in INTERVAL_METHODS:
        raise ValueError(f"unknown interval method {method!r}; valid keys: {sorted(INTERVAL_METHODS)}")
    if values.size < 2 or not np.all(np.isfinite(values)):
        raise ValueError("a confidence interval needs at least two finite critical wind speeds")
    if not 0.0 < confidence < 1.0:
        raise ValueError("confidence must lie in (0, 1)")
    low, high = INTERVAL_METHODS[method](values, confidence, rng, n_resamples)
    return MeanWithInterval(float(values.mean()), low, high, float(values.std(ddof=1)),
                            int(values.size), float(confidence), method)

"""The unsteady runs' settings shared by the Chinese-hat gust and the stochastic method: the gust runs' timing,
the assessment start, and the statistics of the stochastic method (EN 14067-6 Annex J as the seed describes it)."""
from __future__ import annotations

from dataclasses import dataclass

from wind.records import spec


@dataclass(frozen=True)
class UnsteadySettings:
    """Timing of the gust runs and the statistics of the stochastic method (EN 14067-6 Annex J)."""

    assessment_start_time_s: float = spec("s", "unsteady runs: the maximum is searched from this time on (the "
                                          "seed's 10 s ramp allowance, sec. 5.2)", 10.0, min=0.0, max=3600.0)
    gust_peak_time_s: float = spec("s", "time at which the gust peak meets the assessed running gear "
                                   "(after the load ramp)", 20.0, min_exclusive=0.0, max=3600.0)
    gust_end_time_s: float = spec("s", "simulated time of a gust run", 30.0, min_exclusive=0.0, max=3600.0)
    realisations: int = spec("-", "stochastic: realisations (random phase sets) per point", 20, min=2, max=10000)
    seed: int = spec("-", "stochastic: base seed; realisation k uses SeedSequence(seed).spawn", 2015, min=0,
                     max=2**63 - 1)
    confidence: float = spec("-", "confidence level of the interval of the mean", 0.95, min_exclusive=0.0,
                             max_exclusive=1.0)
    interval_method: str = spec("-", "student_t or bootstrap", "student_t", choices=("student_t", "bootstrap"))

    def __post_init__(self):
        if not self.assessment_start_time_s < self.gust_peak_time_s < self.gust_end_time_s:
            raise ValueError("unsteady: need assessment_start_time_s < gust_peak_time_s < gust_end_time_s")
        if self.gust_end_time_s <= self.gust_peak_time_s:
            raise ValueError("unsteady.gust_end_time_s must be later than unsteady.gust_peak_time_s")

"""Annex J statistics: reproducible seeds, Student-t and bootstrap intervals, 1/sqrt(N) narrowing."""
import math

import numpy as np
import pytest
from scipy import special, stats

from assessment.criterion.statistics import (
    mean_confidence_interval, realisation_generator, realisation_seed, realisation_seeds,
)


def test_realisation_seed_does_not_depend_on_n():
    few, many = realisation_seeds(1234, 5), realisation_seeds(1234, 50)
    for k in range(5):
        assert np.array_equal(few[k].generate_state(4), many[k].generate_state(4))
        assert np.array_equal(few[k].generate_state(4), realisation_seed(1234, k).generate_state(4))
    states = {tuple(s.generate_state(2)) for s in many}
    assert len(states) == 50
    assert realisation_generator(1234, 3).random() == np.random.default_rng(many[3]).random()
    assert realisation_generator(1235, 3).random() != realisation_generator(1234, 3).random()


def test_student_t_interval_formula():
    values = np.array([24.1, 25.3, 23.8, 26.0, 24.9, 25.5])
    result = mean_confidence_interval(values)
    half = stats.t.ppf(0.975, 5) * np.std(values, ddof=1) / math.sqrt(6)
    assert (result.ci_low_ms, result.ci_high_ms) == pytest.approx((values.mean() - half,
                                                                   values.mean() + half))
    assert result.realisations == 6 and result.method == "student_t"


@pytest.mark.validation
def test_student_t_coverage_for_normal_samples():
    # 2000 intervals of N = 10 normal values cover the true mean with probability 0.95 exactly;
    # the observed rate has sd sqrt(0.95 0.05 / 2000) = 0.0049; band 4 sd
    rng = np.random.default_rng(99)
    hits = sum(
        r.ci_low_ms <= 25.0 <= r.ci_high_ms
        for r in (mean_confidence_interval(rng.normal(25.0, 1.5, 10)) for _ in range(2000)))
    assert abs(hits / 2000 - 0.95) < 4 * math.sqrt(0.95 * 0.05 / 2000)


def _log_std_moments(n):
    """Mean offset and variance of ln s for n normal samples (s^2 ~ sigma^2 chi2_k/k, k = n - 1):
    E[ln s] - ln sigma = (psi(k/2) - ln(k/2))/2, Var[ln s] = psi'(k/2)/4."""
    k = n - 1
    return (special.digamma(k / 2) - math.log(k / 2)) / 2, special.polygamma(1, k / 2) / 4


def test_interval_narrows_as_one_over_sqrt_n():
    # h_N / h_4N = 2 (t_{N-1}/t_{4N-1}) (s_N / s_4N). Averaging ln of this over R independent
    # repeats gives ln(2 t_{N-1}/t_{4N-1}) + E[ln s_N] - E[ln s_4N], with sd
    # sqrt((Var ln s_N + Var ln s_4N)/R) (t quantiles and chi-square moments, exact for normal data);
    # band 4 sd.
    n, repeats = 20, 200
    rng = np.random.default_rng(2015)
    log_ratios = []
    for _ in range(repeats):
        small = mean_confidence_interval(rng.normal(25.0, 1.5, n))
        large = mean_confidence_interval(rng.normal(25.0, 1.5, 4 * n))
        log_ratios.append(math.log(small.half_width_ms / large.half_width_ms))
    t_ratio = stats.t.ppf(0.975, n - 1) / stats.t.ppf(0.975, 4 * n - 1)
    (bias_n, var_n), (bias_4n, var_4n) = _log_std_moments(n), _log_std_moments(4 * n)
    expected = math.log(2.0 * t_ratio) + bias_n - bias_4n
    assert np.mean(log_ratios) == pytest.approx(expected, abs=4 * math.sqrt((var_n + var_4n) / repeats))


def test_bootstrap_is_seeded_and_close_to_student_t_for_large_n():
    values = np.random.default_rng(5).normal(25.0, 1.5, 200)
    first = mean_confidence_interval(values, method="bootstrap", rng=np.random.default_rng(1))
    again = mean_confidence_interval(values, method="bootstrap", rng=np.random.default_rng(1))
    assert (first.ci_low_ms, first.ci_high_ms) == (again.ci_low_ms, again.ci_high_ms)
    # normal data: the bootstrap half-width estimates z s sqrt((n-1)/n)/sqrt(n); with 9999 resamples
    # each quantile has a Monte-Carlo error ~1 % of the half-width, t_199/z = 1.006: 5 % band
    student = mean_confidence_interval(values)
    assert first.half_width_ms == pytest.approx(student.half_width_ms, rel=0.05)


def test_invalid_inputs():
    with pytest.raises(ValueError, match="valid keys"):
        mean_confidence_interval([1.0, 2.0], method="wilson")
    with pytest.raises(ValueError, match="Generator"):
        mean_confidence_interval([1.0, 2.0], method="bootstrap")
    with pytest.raises(ValueError, match="at least two"):
        mean_confidence_interval([25.0])

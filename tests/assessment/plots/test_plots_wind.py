"""Wind plots (seed Fig. 5, 6, 16, 17): figures are returned, drawn data equal the models."""
import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from assessment.plots.wind import (
    plot_admittance, plot_wheel_forces, plot_wind_history, plot_wind_spectra,
)
from wind.admittance import AdmittanceParameters, admittance_squared
from wind.turbulence import cooper_spectrum


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def test_spectra_three_speeds_log_log():
    fig = plot_wind_spectra()
    ax = fig.axes[0]
    assert len(ax.lines) == 3 and ax.get_xscale() == "log" and ax.get_yscale() == "log"
    f, s = ax.lines[1].get_data()
    assert s == pytest.approx(cooper_spectrum(f, 20.0, 400 / 3.6, math.pi / 2))
    assert "400 km/h" in ax.get_title()


def test_admittance_plot_uses_given_axes_and_data():
    fig0, ax0 = plt.subplots()
    params = AdmittanceParameters(model="seed", k_hat=1.0, xi_hat=0.3, f_hat_factor=2.0,
                                  f_hat_scales_with_sin_yaw=False, source="test")
    fig = plot_admittance({"test": params}, ax=ax0)
    assert fig is fig0 and len(ax0.lines) == 1
    x, y = ax0.lines[0].get_data()
    assert y == pytest.approx(admittance_squared(x, params))
    assert len(plot_admittance().axes[0].lines) == 4


def test_wind_history_and_wheel_forces():
    time = np.linspace(0, 110, 1101)
    fig = plot_wind_history(time, {"front": 20 + np.sin(time), "rear": 20 + np.cos(time)})
    assert len(fig.axes[0].lines) == 2
    forces = {f"Q{i}": 57727.0 - 1000.0 * i * time / 110 for i in range(4)}
    fig = plot_wheel_forces(time, forces, 0.9 * time / 110)
    force_ax, unloading_ax = fig.axes
    assert len(force_ax.lines) == 4 and len(unloading_ax.lines) == 2
    assert force_ax.lines[0].get_ydata()[0] == pytest.approx(57.727)      # plotted in kN
    assert unloading_ax.lines[1].get_ydata()[0] == pytest.approx(0.9)      # the limit line

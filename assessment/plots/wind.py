"""Plots of the unsteady-wind models and transient results, after the seed's Fig. 5, 6, 16 and 17.

matplotlib is imported inside each function; each takes ``ax=None`` and returns the figure. Every legend lies
below its axes (``assessment.plots.legends.legend_below``), where it covers no curve; a figure made here grows
with it.
"""
from __future__ import annotations

import math

import numpy as np

from assessment.plots.legends import legend_below
from wind.units import kmh_to_ms, ms_to_kmh, rad_to_deg
from wind.admittance import AdmittanceParameters, admittance_squared
from wind.turbulence import TurbulenceParameters, cooper_spectrum


def _axes(ax):
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        return fig, ax
    return ax.figure, ax


def _layout(fig, ax_given) -> None:
    """Lay out a figure this module created (every label inside it); a caller's figure is the caller's."""
    if ax_given is None:
        fig.tight_layout()


def plot_wind_spectra(mean_wind_speeds_ms=(10.0, 20.0, 30.0), train_speed_ms: float = kmh_to_ms(400.0),
                      wind_angle_rad: float = math.pi / 2,
                      params: TurbulenceParameters = TurbulenceParameters(), frequency_hz=None,
                      ax=None):
    """Cooper spectra S_u(f) for several mean wind speeds, log-log (seed Fig. 5).

    Parameters
    ----------
    mean_wind_speeds_ms : sequence of float
        Mean wind speeds u. [m/s]
    train_speed_ms : float
        Train speed v (default 400 km/h). [m/s]
    wind_angle_rad : float
        Wind angle beta_w (default 90 deg). [rad]
    params : TurbulenceParameters
        Spectrum parameters. [-]
    frequency_hz : array_like or None
        Frequencies (default 1e-3..1e2 Hz, log-spaced). [Hz]
    ax : matplotlib.axes.Axes or None
        Axes to draw into. [-]
    """
    ax_given = ax
    fig, ax = _axes(ax)
    f = np.logspace(-3, 2, 400) if frequency_hz is None else np.asarray(frequency_hz, dtype=float)
    for u in mean_wind_speeds_ms:
        ax.loglog(f, cooper_spectrum(f, u, train_speed_ms, wind_angle_rad, params),
                  label=f"u = {u:g} m/s")
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("S_u [m²/s² / Hz]")
    ax.set_title(f"Cooper spectrum, v = {ms_to_kmh(train_speed_ms):.0f} km/h, "
                 f"β_w = {rad_to_deg(wind_angle_rad):.0f}°")
    ax.grid(True, which="both", alpha=0.3)
    legend_below(ax, grow=ax_given is None)
    _layout(fig, ax_given)
    return fig


def _example_admittances():
    triples = ((1.0, 1.0, 2.0), (1.0, 0.5, 2.0), (1.0, 0.2, 1.0), (1.5, 0.7, 3.0))
    return {f"k̂={k:g}, ξ̂={xi:g}, f̂={fh:g}": AdmittanceParameters(
        model="seed", k_hat=k, xi_hat=xi, f_hat_factor=fh, f_hat_scales_with_sin_yaw=False,
        source="illustrative parameter triple") for k, xi, fh in triples}


def plot_admittance(parameters: dict | None = None, normalised_frequency=None,
                    yaw_angle_rad: float = math.pi / 2, ax=None):
    """Aerodynamic admittance |X(f~)|^2 for several parameter triples (seed Fig. 6).

    Parameters
    ----------
    parameters : dict of str to AdmittanceParameters or None
        Label -> parameters (default: illustrative triples including the seed's k^ = xi^ = 1, f^ = 2). [-]
    normalised_frequency : array_like or None
        f~ values (default 1e-2..1e2). [-]
    yaw_angle_rad : float
        Mean yaw angle for f^ = factor sin(beta). [rad]
    ax : matplotlib.axes.Axes or None
        Axes to draw into. [-]
    """
    ax_given = ax
    fig, ax = _axes(ax)
    f_tilde = (np.logspace(-2, 2, 400) if normalised_frequency is None
               else np.asarray(normalised_frequency, dtype=float))
    for label, params in (parameters or _example_admittances()).items():
        ax.loglog(f_tilde, admittance_squared(f_tilde, params, yaw_angle_rad), label=label)
    ax.set_xlabel("normalised frequency f~ [-]")
    ax.set_ylabel("|X(f~)|² [-]")
    ax.set_title("aerodynamic admittance, eq. (7)")
    ax.grid(True, which="both", alpha=0.3)
    legend_below(ax, grow=ax_given is None)
    _layout(fig, ax_given)
    return fig


def plot_wind_history(time_s, wind_speeds_ms, ax=None):
    """Wind speed over time (seed Fig. 16).

    Parameters
    ----------
    time_s : array_like
        Time. [s]
    wind_speeds_ms : array_like or dict of str to array_like
        One series, or label -> series (e.g. per load component or running gear). [m/s]
    ax : matplotlib.axes.Axes or None
        Axes to draw into. [-]
    """
    ax_given = ax
    fig, ax = _axes(ax)
    series = wind_speeds_ms if isinstance(wind_speeds_ms, dict) else {"u(t)": wind_speeds_ms}
    for label, values in series.items():
        ax.plot(time_s, values, label=label, linewidth=0.8)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("wind speed [m/s]")
    ax.grid(True, alpha=0.3)
    legend_below(ax, grow=ax_given is None)
    _layout(fig, ax_given)
    return fig


def plot_wheel_forces(time_s, wheel_forces_n: dict, filtered_unloading, limit: float = 0.9,
                      ax=None, styles: dict | None = None, maximum: tuple | None = None):
    """Wheel forces and filtered unloading over time on twin axes (seed Fig. 17).

    Parameters
    ----------
    time_s : array_like
        Time. [s]
    wheel_forces_n : dict of str to array_like
        Label -> vertical wheel force Q(t). [N]
    filtered_unloading : array_like or dict of str to array_like
        Filtered dQ/Q0 (one series, or label -> series per running gear). [-]
    limit : float
        Criterion drawn as a horizontal line. [-]
    ax : matplotlib.axes.Axes or None
        Axes for the wheel forces; the unloading goes on a twin axis. [-]
    styles : dict of str to dict, optional
        Label of a wheel force -> line properties (colour, line style, ...) for that curve. [-]
    maximum : tuple, optional
        (time [s], value [-], text): the instant the result is read, marked on the unloading axis with a
        vertical line and a dot, the text the dot's legend entry (nothing is written over the curves). [-]

    Notes
    -----
    The legend (forces, unloading, limit, the marked instant) lies below the axes, in three columns.
    """
    ax_given = ax
    fig, ax = _axes(ax)
    for label, force in wheel_forces_n.items():
        style = {"linewidth": 0.8, **((styles or {}).get(label) or {})}
        ax.plot(time_s, np.asarray(force) / 1e3, label=label, **style)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("wheel force Q [kN]")
    twin = ax.twinx()
    unloading = (filtered_unloading if isinstance(filtered_unloading, dict)
                 else {"filtered ΔQ/Q0": filtered_unloading})
    line_styles = ("-", "--", ":", "-.")
    for i, (label, values) in enumerate(unloading.items()):
        twin.plot(time_s, values, color="black", linewidth=1.2, linestyle=line_styles[i % len(line_styles)],
                  label=label)
    twin.axhline(limit, color="red", linestyle="--", label=f"limit {limit:g}")
    twin.set_ylabel("wheel unloading ΔQ/Q0 [-]")
    if maximum is not None:
        t_max, value, text = maximum
        twin.axvline(t_max, color="red", linewidth=0.8, linestyle=":")
        twin.plot([t_max], [value], "o", color="red", markersize=5, label=" ".join(str(text).split()))
    lines = ax.get_legend_handles_labels()
    more = twin.get_legend_handles_labels()
    legend_below(ax, lines[0] + more[0], lines[1] + more[1], ncol=3, grow=ax_given is None)
    ax.grid(True, alpha=0.3)
    _layout(fig, ax_given)
    return fig

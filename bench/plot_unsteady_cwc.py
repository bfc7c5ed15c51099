#!/usr/bin/env python3
"""Steady, Chinese-hat and stochastic CWC of the default coach, the stochastic one with both load
linearisations (TurbulenceParameters.load_fluctuation "linearised" and "seed_literal"): the figure
docs/figures/unsteady_cwc.png and a table of the curves.

Each curve is a run of the CLI (run_cwc.py, default vehicle and scenario, a_q = 0, 15 train speeds
120-400 km/h), stored under ``--out-root``; ``--plot-only`` redraws from stored runs and ``--resume``
continues interrupted ones. Run: ``python bench/plot_unsteady_cwc.py [--realisations 20] [--jobs 2]``.
"""
import argparse
import csv
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

RUNS = {  # name -> (CLI wind model, turbulence.load_fluctuation or None, label)
    "steady": ("steady", None, "steady wind (static equilibrium)"),
    "chinese_hat": ("chinese_hat", None, "Chinese-hat gust (peak speed, assumed constants)"),
    "stochastic_linearised": ("stochastic", "linearised", "stochastic, linearised eq. (1)-(2) (default)"),
    "stochastic_seed_literal": ("stochastic", "seed_literal", "stochastic, seed's eq. (6) factor rho A c u"),
}


def _scenario_file(out_root, load_fluctuation):
    """The default scenario with turbulence.load_fluctuation set, written beside the runs."""
    import yaml
    from assessment.settings.resources import default_scenario_file
    from assessment.settings.scenario import Scenario
    from wind.records import dump_record, load_record

    base = load_record(Scenario, default_scenario_file())
    data = dump_record(base)
    data["turbulence"]["load_fluctuation"] = load_fluctuation
    data["reference_curves"] = [str((Path(default_scenario_file()).parent / f).resolve())
                                for f in base.reference_curves]
    path = out_root / f"scenario_{load_fluctuation}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False, width=110), encoding="utf-8")
    return path


def run_curves(out_root, names, realisations, jobs, resume):
    out_root.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "EXUDYN_SUPPRESS_UI_WINDOW_OPEN": "1", "MPLBACKEND": "Agg"}
    for name in names:
        wind, form, _ = RUNS[name]
        cmd = [sys.executable, str(ROOT / "run_cwc.py"), "--wind", wind, "--aq", "0", "--no-plot", "--quiet",
               "--out", str(out_root / name), "--jobs", str(jobs), "--resume" if resume else "--force"]
        if form is not None:
            cmd += ["--scenario", str(_scenario_file(out_root, form)), "--realisations", str(realisations)]
        print("running", " ".join(cmd[1:]), flush=True)
        done = subprocess.run(cmd, cwd=ROOT, env=env)
        if done.returncode not in (0, 3):
            raise SystemExit(f"{name}: run_cwc.py exited with {done.returncode}")


def read_curve(folder):
    with open(folder / "cwc.csv", newline="", encoding="utf-8") as fh:
        rows = [r for r in csv.DictReader(fh) if float(r["a_q_ms2"]) == 0.0]

    def num(text):
        return float(text) if text not in ("", None) else float("nan")
    return {key: [num(r[key]) for r in rows] for key in
            ("train_speed_kmh", "critical_wind_speed_ms", "ci_low_ms", "ci_high_ms", "realisations")}


def gust_mean_curve(folder):
    """The Chinese-hat curve as the mean wind speed: reported (peak) speed / gust factor of that run."""
    import yaml
    from wind.gust import ChineseHatParameters, mean_from_reported_ms
    from wind.records import from_mapping

    inputs = yaml.safe_load((folder / "inputs.yaml").read_text(encoding="utf-8"))
    gust = from_mapping(ChineseHatParameters, inputs["scenario"]["gust"])
    curve = read_curve(folder)
    curve["critical_wind_speed_ms"] = [float(mean_from_reported_ms(u, gust)) for u in curve["critical_wind_speed_ms"]]
    return curve, gust


def plot(out_root, figure, names):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    curves, labels = {}, {}
    for n in names:
        curves[n], labels[n] = read_curve(out_root / n), RUNS[n][2]
        if n == "chinese_hat":  # the same run as the mean wind speed, right after the reported (peak) one
            curves["chinese_hat_mean"], gust = gust_mean_curve(out_root / n)
            labels["chinese_hat_mean"] = f"Chinese-hat gust as mean wind (peak / {gust.gust_factor:.3f})"
    names = list(curves)
    steady = np.array(curves["steady"]["critical_wind_speed_ms"])
    fig, (ax, rel) = plt.subplots(2, 1, figsize=(7.2, 7.6), sharex=True, gridspec_kw={"height_ratios": (3, 2)})
    styles = {"steady": ("k", "-", "o"), "chinese_hat": ("tab:green", "--", "s"),
              "chinese_hat_mean": ("tab:green", "-.", "D"),
              "stochastic_linearised": ("tab:red", "-", "^"), "stochastic_seed_literal": ("tab:blue", ":", "v")}
    for name, c in curves.items():
        v, u = np.array(c["train_speed_kmh"]), np.array(c["critical_wind_speed_ms"])
        color, line, marker = styles[name]
        n = int(np.nanmax(c["realisations"])) if np.isfinite(c["realisations"]).any() else 0
        label = labels[name] + (f", mean of {n} realisations, 95 % CI" if n else "")
        ax.plot(v, u, color=color, linestyle=line, marker=marker, markersize=4, label=label)
        rel.plot(v, u / steady, color=color, linestyle=line, marker=marker, markersize=4)
        if n:
            lo, hi = np.array(c["ci_low_ms"]), np.array(c["ci_high_ms"])
            ax.fill_between(v, lo, hi, color=color, alpha=0.2, linewidth=0)
            rel.fill_between(v, lo / steady, hi / steady, color=color, alpha=0.2, linewidth=0)
    ax.set_ylabel("critical wind speed [m/s]")
    ax.set_title("CWC of the default coach (five-mass model, a_q = 0, beta_w = 90 deg)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    rel.set_xlabel("train speed v [km/h]")
    rel.set_ylabel("ratio to the steady CWC [-]")
    rel.grid(True, alpha=0.3)
    fig.tight_layout()
    figure.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(figure, dpi=110)
    plt.close(fig)
    print(f"wrote {figure}")
    header = "| v [km/h] | " + " | ".join(names) + " |"
    print(header + "\n|" + "---|" * (len(names) + 1))
    for i, v in enumerate(curves["steady"]["train_speed_kmh"]):
        cells = []
        for n in names:
            c = curves[n]
            u = c["critical_wind_speed_ms"][i]
            extra = (f" [{c['ci_low_ms'][i]:.2f}, {c['ci_high_ms'][i]:.2f}]"
                     if np.isfinite(c["ci_low_ms"][i]) else "")
            cells.append(f"{u:.2f}{extra} ({u / steady[i]:.3f})")
        print(f"| {v:.0f} | " + " | ".join(cells) + " |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out-root", type=Path, default=ROOT / "results" / "unsteady_cwc")
    parser.add_argument("--figure", type=Path, default=ROOT / "docs" / "figures" / "unsteady_cwc.png")
    parser.add_argument("--realisations", type=int, default=20)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--only", nargs="+", choices=sorted(RUNS), help="compute only these curves")
    parser.add_argument("--resume", action="store_true", help="continue stored runs")
    parser.add_argument("--plot-only", action="store_true", help="draw from the stored runs")
    args = parser.parse_args()
    if not args.plot_only:
        run_curves(args.out_root, args.only or list(RUNS), args.realisations, args.jobs, args.resume)
    plot(args.out_root, args.figure, [n for n in RUNS if (args.out_root / n / "cwc.csv").exists()])


if __name__ == "__main__":
    main()

"""The input files shipped with the tool (package data under ``assessment/data``).

They are found with :mod:`importlib.resources`, so the defaults work from a checkout, an editable
install and a plain ``pip install`` alike. ``run_cwc.py copy-inputs DIR`` copies them for editing.
"""
from importlib.resources import files
from pathlib import Path

DATA_PACKAGE = "assessment"


def data_dir() -> Path:
    """Folder of the shipped inputs (``vehicles/``, ``aero/``, ``scenarios/``, ``reference_curves/``)."""
    return Path(str(files(DATA_PACKAGE) / "data"))


def data_file(*parts: str) -> Path:
    """Path of one shipped input file, e.g. ``data_file("vehicles", "ice3_intermediate.yaml")``."""
    return data_dir().joinpath(*parts)


def default_vehicle_file() -> Path:
    """The default vehicle: an ICE 3-like intermediate coach."""
    return data_file("vehicles", "ice3_intermediate.yaml")


def default_scenario_file() -> Path:
    """The default scenario: the seed's plot_CWC defaults under steady wind."""
    return data_file("scenarios", "default.yaml")


def copy_inputs(folder: str | Path) -> tuple[list[Path], list[Path]]:
    """Copy the shipped inputs into ``folder`` (its sub-folders as shipped); existing files are kept.

    Returns
    -------
    copied, kept : list of Path
        The files copied, and the files that were already there and were left as they are (an earlier
        copy, perhaps edited).
    """
    import shutil
    target = Path(folder)
    copied, kept = [], []
    for source in sorted(data_dir().rglob("*.yaml")):
        dest = target / source.relative_to(data_dir())
        if dest.exists():
            kept.append(dest)
            continue
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source, dest)
        copied.append(dest)
    return copied, kept

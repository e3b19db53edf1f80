"""``railnet etcs``: ETCS braking-curve tools."""

from __future__ import annotations

import csv
import io
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from railnet.cliutil import exit_with_problems
from railnet.commands.grid import parse_grid
from railnet.errors import InputError
from railnet.signalling.frame import load_frame
from railnet.signalling.subset026 import CURVE_LABELS, KMH, ceiling_limits

app = typer.Typer(help="ETCS signalling: braking curves after SUBSET-026 3.13 or the RFI A1/A2 approaches.",
                  no_args_is_help=True)


@app.callback()
def _group() -> None:
    """ETCS signalling: braking curves after SUBSET-026 3.13 or the RFI A1/A2 approaches."""


def parse_speeds(text: str) -> np.ndarray:
    """Speeds [km/h] of ``--speeds`` (:func:`railnet.commands.grid.parse_grid`: TO included), all >= 0."""
    return np.array(parse_grid(text, "--speeds", 0.0, None, "km/h"))


def _fmt(x: float) -> str:
    return f"{x:.4f}".rstrip("0").rstrip(".") if np.isfinite(x) else "nan"


def curves_csv(frame_path: str | Path, speeds_kmh: np.ndarray) -> str:
    """The CSV text (curve, speed_kmh, distance_before_target_m) for a frame file."""
    frame = load_frame(frame_path)
    speeds_mps = np.asarray(speeds_kmh, dtype=float) * KMH
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["curve", "speed_kmh", "distance_before_target_m"])
    for label in CURVE_LABELS:
        vals = frame.value(label, speeds_mps)
        if vals is None:
            continue
        for v, x in zip(speeds_kmh, np.atleast_1d(vals), strict=True):
            w.writerow([label, _fmt(float(v)), _fmt(float(x))])
    return buf.getvalue()


def limits_csv(frame_path: str | Path, permitted_kmh: np.ndarray) -> str:
    """The CSV text (permitted_kmh, warning_kmh, sbi_kmh, ebi_kmh) of the ceiling speed limits of a frame file.

    RFI frames: Eq 3.45-3.50 (A1) or Eq 3.51-3.57 (A2); SUBSET-026 frames: the ceiling supervision limits (3.13.9.2).
    """
    frame = load_frame(frame_path)
    v_p = np.asarray(permitted_kmh, dtype=float) * KMH
    if frame.rfi_curves is not None:
        lim = frame.rfi_curves.speed_limits(v_p)
    else:
        lim = ceiling_limits(v_p, frame.fixed)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["permitted_kmh", "warning_kmh", "sbi_kmh", "ebi_kmh"])
    for k, v in enumerate(np.atleast_1d(permitted_kmh)):
        w.writerow([_fmt(float(v))] + [_fmt(float(np.atleast_1d(lim[key])[k]) / KMH)
                                       for key in ("warning", "sbi", "ebi")])
    return buf.getvalue()


def _write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


SPEEDS_HELP = "Speeds in km/h, FROM:TO:STEP with TO included (e.g. 0:200:5), or a list like 40,80,120."


def _print_csv(table: Callable[[Path, np.ndarray], str], frame: Path, speeds: str, out: Path | None) -> None:
    """Print ``table(frame, speeds)`` (CSV text); also write it to ``out``; bad input: the problems, exit 2."""
    try:
        text = table(frame, parse_speeds(speeds))
    except InputError as exc:
        exit_with_problems(exc.problems)
    if out is not None:
        _write_atomic(out, text)
    sys.stdout.write(text)


@app.command("curves")
def curves(
    frame: Annotated[Path, typer.Argument(help="Frame YAML file: train, national_values, track, target.",
                                          show_default=False)],
    speeds: Annotated[str, typer.Option("--speeds", help=SPEEDS_HELP)] = "0:200:5",
    out: Annotated[Path | None, typer.Option("--out", help="Also write the CSV to this file.")] = None,
) -> None:
    """Print the braking-curve table of FRAME as CSV: curve, speed_kmh, distance_before_target_m.

    Curves: A_Safe (safe deceleration in m/s2 where the EBD has that speed), EBD, EBI, SBD, SBI1, SBI2, Warning,
    Permitted, Indication, Guidance (distances before the target in m; negative = beyond the target).
    With national_model rfi_a1/rfi_a2 only A_Safe, EBD, EBI, SBI2 (S_SBI), Warning and Permitted are defined, from
    the target speed up (nan below it). The ceiling speed limits are printed by `railnet etcs limits`.

    Example:

        railnet etcs curves tests/data/etcs/era_gamma_passenger.yaml --speeds 0:180:20 --out curves.csv
    """
    _print_csv(curves_csv, frame, speeds, out)


@app.command("limits")
def limits(
    frame: Annotated[Path, typer.Argument(help="Frame YAML file: train, national_values, track, target.",
                                          show_default=False)],
    speeds: Annotated[str, typer.Option("--speeds", help="Permitted speeds V_P. " + SPEEDS_HELP)] = "0:200:10",
    out: Annotated[Path | None, typer.Option("--out", help="Also write the CSV to this file.")] = None,
) -> None:
    """Print the ceiling speed limits of FRAME per permitted speed as CSV: permitted_kmh, warning_kmh, sbi_kmh,
    ebi_kmh.

    RFI frames: V_W, V_SBI, V_EBI of thesis Eq 3.45-3.50 (A1) or Eq 3.51-3.57 (A2); SUBSET-026 frames: the
    ceiling supervision limits of SUBSET-026 3.13.9.2.

    Example:

        railnet etcs limits tests/data/etcs/rfi_a1.yaml --speeds 0:200:50
    """
    _print_csv(limits_csv, frame, speeds, out)

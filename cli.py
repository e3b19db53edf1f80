"""railnet command-line interface (installed as the ``railnet`` command)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from railnet.commands import study as study_commands
from railnet.errors import InputError

app = typer.Typer(help="railnet: co-simulation of electrified railways (vehicle dynamics, DC traction power, ETCS).",
                  no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False)
app.add_typer(study_commands.app, name="study")


def _fail(exc: InputError) -> None:
    for p in exc.problems:
        typer.echo(str(p), err=True)
    raise typer.Exit(2)


@app.command()
def run(
    scenario: Annotated[Path, typer.Argument(help="scenario YAML file")],
    out: Annotated[Path, typer.Option("--out", help="output directory (may exist; other files are kept)")],
    dt: Annotated[float | None, typer.Option("--dt", help="time step [s], overrides the scenario's dt_s")] = None,
    until: Annotated[float | None, typer.Option("--until", help="stop the clock at this time [s]")] = None,
    fmt: Annotated[str, typer.Option("--format", help="table format: parquet or csv")] = "parquet",
    plot: Annotated[bool, typer.Option(help="write speed_forces.png")] = True,
) -> None:
    """Run a scenario and write summary.json, trains.*, substations.*, storage.*, events.*, energy.csv.

    Example: railnet run timetables/single/etr1000_direttissima.yaml --out out/etr1000
    """
    import time

    from railnet import load_scenario, simulate
    from railnet.cliutil import progress_bar

    if fmt not in ("parquet", "csv"):
        _fail(InputError.single("--format", "", f"must be parquet or csv, got {fmt!r}"))
    if dt is not None and not 0 < dt <= 10:
        _fail(InputError.single("--dt", "", f"must be in (0, 10] s, got {dt}"))
    if until is not None and until <= 0:
        _fail(InputError.single("--until", "", f"must be > 0 s, got {until}"))
    if out.exists() and not out.is_dir():
        _fail(InputError.single("--out", "", f"must be a directory, {out} is a file"))
    t0 = time.perf_counter()
    try:
        scn = load_scenario(scenario)
        with progress_bar(until or None) as progress:
            res = simulate(scn, dt_s=dt, until_s=until if until is not None else scn.spec.until_s, progress=progress)
    except InputError as exc:
        _fail(exc)
    res.summary["wall_s"] = time.perf_counter() - t0
    res.summary["real_time_factor"] = res.summary["simulated_s"] / max(res.summary["wall_s"], 1e-9)
    try:
        res.write(out, fmt, plot=plot)
    except OSError as exc:
        typer.echo(f"{out}: cannot write the results: {exc.strerror or exc}", err=True)
        raise typer.Exit(1) from None
    s = res.summary
    typer.echo(f"{s['scenario']}: {s['simulated_s']:.1f} s simulated in {s['steps']} steps; "
               f"drawn {s['energy_kwh']['traction']:.1f} kWh, regenerated {s['energy_kwh']['regen_to_line']:.1f} kWh; "
               f"results in {out}")


@app.command()
def validate(files: Annotated[list[Path], typer.Argument(help="input files (kind inferred from content)")]) -> None:
    """Validate input files; exit 0 when all are valid, 2 with `FILE: field.path: message` lines otherwise.

    Example: railnet validate topologies/direttissima.yaml timetables/single/etr1000_validation.yaml
    """
    from railnet.model.loader import validate_file

    bad: list[InputError] = []
    for f in files:
        try:
            kind = validate_file(f)
            typer.echo(f"{f}: valid {kind}")
        except InputError as exc:
            bad.append(exc)
    if bad:
        seen: set[str] = set()  # a topology shared by several scenarios is reported once
        for exc in bad:
            for p in exc.problems:
                if str(p) not in seen:
                    seen.add(str(p))
                    typer.echo(str(p), err=True)
        raise typer.Exit(2)


@app.command("list")
def list_cmd() -> None:
    """List bundled topologies, timetables/scenarios and rolling stock, and where they are.

    Example: railnet list
    """
    from railnet import paths

    for kind, files in paths.bundled_files().items():
        base = {"topologies": paths.topologies_dir(), "timetables": paths.timetables_dir(),
                "rollingstock": paths.rollingstock_dir()}[kind]
        typer.echo(f"{kind} ({base}):")
        for f in files:
            typer.echo(f"  {f.relative_to(base)}")


@app.command()
def report(run_dir: Annotated[Path, typer.Argument(help="output directory of `railnet run`")]) -> None:
    """Figures of a finished run: per-train speed/current/voltage/power panels and substation loading (PNG).

    Example: railnet report out/etr1000
    """
    import json

    from railnet.report.figures import read_table, substations_png, train_panels_png

    summary_path = run_dir / "summary.json"
    if not summary_path.is_file():
        _fail(InputError.single(str(run_dir), "", "no summary.json: not a complete railnet run directory"))
    summary = json.loads(summary_path.read_text())
    trains = read_table(run_dir, "trains")
    if trains is None or trains.empty:
        _fail(InputError.single(str(run_dir), "trains", "no trains table (trains.parquet or trains.csv)"))
    written = [train_panels_png(trains, tid, run_dir / f"report_{tid}.png") for tid in summary["trains"]]
    subs = read_table(run_dir, "substations")
    if subs is not None and not subs.empty:
        written.append(substations_png(subs, run_dir / "report_substations.png"))
    for p in written:
        typer.echo(str(p))


@app.command()
def bench(
    quick: Annotated[bool, typer.Option(help="fewer repetitions")] = False,
    pandapower_venv: Annotated[Path | None, typer.Option(
        help="virtual environment with pandapower (created if missing) to time its DC power flow side by side")] = None,
) -> None:
    """Measure speed: the single ETR 1000 Firenze -> Roma run (wall time, real-time factor) on an ideal supply and
    on the DC network, and one network snapshot against pandapower.

    Example: railnet bench --pandapower-venv ~/.cache/railnet-pandapower
    """
    from railnet.bench import run_benchmarks

    try:
        for line in run_benchmarks(quick=quick, pandapower_venv=pandapower_venv):
            typer.echo(line)
    except InputError as exc:
        _fail(exc)


try:
    from railnet.commands import etcs as _etcs

    app.add_typer(_etcs.app, name="etcs", help="ETCS braking curves (SUBSET-026, RFI A1/A2).")
except ImportError:  # pragma: no cover - the ETCS commands are optional while being developed
    pass


def main() -> None:
    """Entry point of the ``railnet`` console script."""
    try:
        app()
    except KeyboardInterrupt:
        typer.echo("interrupted: no partial output files were left in place", err=True)
        sys.exit(130)


if __name__ == "__main__":
    main()

"""railnet command-line interface (installed as the ``railnet`` command)."""

from __future__ import annotations

import os
import signal
import sys
from pathlib import Path
from typing import Annotated


def _memory_settings() -> None:
    """Keep a long run's peak memory flat (issue 8: a whole day within 10 % of 3 h). Arrow's buffers come from the
    C library's allocator (its default mimalloc pool keeps freed pages: 45-75 MB of a day run's peak), and glibc's
    mmap threshold is fixed at 1 MB: by default it rises each time a large block is freed, after which the
    streamed tables' 8 MB buffers come from the heap and their pages stay (tens of MB, varying run to run).
    Workers started from here inherit both through the environment; a value the user set is kept."""
    os.environ.setdefault("ARROW_DEFAULT_MEMORY_POOL", "system")
    os.environ.setdefault("MALLOC_MMAP_THRESHOLD_", "1048576")
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL("libc.so.6").mallopt(-3, int(os.environ["MALLOC_MMAP_THRESHOLD_"]))  # M_MMAP_THRESHOLD
        except (OSError, AttributeError, ValueError):
            pass  # not glibc: its default stays


if Path(sys.argv[0]).name == "railnet":
    # the console script starting: a SIGINT/SIGTERM during the imports ends it quietly (nothing is written yet);
    # main() then installs the handlers that clean a run's temporary files
    for _sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(_sig, lambda signum, _frame: sys.exit(128 + signum))

_memory_settings()

import typer  # noqa: E402

from railnet import _numba_cache  # noqa: E402
from railnet.cliutil import exit_with_problems, writes_output_dir  # noqa: E402
from railnet.commands import study as study_commands  # noqa: E402
from railnet.errors import InputError  # noqa: E402

app = typer.Typer(help="railnet: co-simulation of electrified railways (vehicle dynamics, DC traction power, ETCS).",
                  no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False,
                  rich_markup_mode=None)  # help texts are plain: "[s]" and "a:b:step" print as written
app.add_typer(study_commands.app, name="study")
from railnet.commands import optimise as optimise_commands  # noqa: E402

app.add_typer(optimise_commands.app, name="optimise")


# measured: the README's single-train run with an empty kernel cache on a quiet 2-core machine (docs/performance.md)
COLD_COMPILE_S = "1-2 min"


def _fail(exc: InputError) -> None:
    exit_with_problems(exc.problems)


def _print_version(value: bool) -> None:
    if value:
        from railnet import __version__

        typer.echo(f"railnet {__version__}")
        raise typer.Exit()


@app.callback()
def _options(version: Annotated[bool, typer.Option("--version", is_eager=True, callback=_print_version,
                                                   help="print railnet's version and exit")] = False) -> None:
    pass


def _clock_option(name: str, value: str | None) -> float | None:
    """A time-of-day option: seconds or HH:MM[:SS] (as the scenario files take them), > 0; exit 2 otherwise."""
    if value is None:
        return None
    from railnet.model.timetable import parse_clock

    try:
        t_s = parse_clock(value)
    except ValueError as exc:
        _fail(InputError.single(name, "", str(exc)))
    if t_s <= 0:
        _fail(InputError.single(name, "", f"must be > 0 s, got {value}"))
    return t_s


def _warn(warnings: list, shown: set[str]) -> None:
    """Print each warning (``FILE: field: warning: ...``) once to stderr."""
    for w in warnings:
        if str(w) not in shown:
            shown.add(str(w))
            typer.echo(str(w), err=True)


@app.command()
def run(
    scenario: Annotated[Path, typer.Argument(help="scenario YAML file")],
    out: Annotated[Path, typer.Option("--out", help="output directory (may exist; other files are kept)")],
    dt: Annotated[float | None, typer.Option("--dt", help="time step [s], overrides the scenario's dt_s")] = None,
    until_text: Annotated[str | None, typer.Option(
        "--until", help="stop the clock at this time [s] or time of day HH:MM[:SS]")] = None,
    fmt: Annotated[str, typer.Option("--format", help="table format: parquet or csv")] = "parquet",
    plot: Annotated[bool, typer.Option(help="write speed_forces.png")] = True,
) -> None:
    """Run a scenario and write summary.json, trains.*, substations.*, storage.*, events.*, energy.csv.

    Example: railnet run timetables/single/etr1000_direttissima.yaml --out out/etr1000
    """
    import time

    from railnet import load_scenario, simulate
    from railnet.cliutil import LONG_RUN_S, progress_bar
    from railnet.engine.simulate import real_time_factor
    from railnet.io.rundir import Interrupted, RunStaging
    from railnet.scenario import check_budget

    if fmt not in ("parquet", "csv"):
        _fail(InputError.single("--format", "", f"must be parquet or csv, got {fmt!r}"))
    if dt is not None and not 0 < dt <= 10:
        _fail(InputError.single("--dt", "", f"must be in (0, 10] s, got {dt}"))
    until = _clock_option("--until", until_text)
    if out.exists() and not out.is_dir():
        _fail(InputError.single("--out", "", f"must be a directory, {out} is a file"))
    t0 = time.perf_counter()
    staging = RunStaging(out)
    try:
        try:
            staging.open()  # first: a busy or unusable --out fails at once; tables stream into the staging dir
            for note in staging.cleaned:
                typer.echo(f"{out}: {note} (left by an earlier killed run)", err=True)
            scn = load_scenario(scenario)
            _warn(scn.warnings, set())
            if _numba_cache.cold():
                typer.echo(f"compiling numerical kernels, first run of this railnet version on this machine: about "
                           f"{COLD_COMPILE_S} on 2 cores (later runs load them in a second or two)", err=True)
            size = check_budget(scn, dt, until)  # every bound before anything is allocated (as validate checks)
            total_s = size.horizon_s if size.until_given else None  # else only a lower bound
            if size.estimate_s >= LONG_RUN_S:
                typer.echo(f"{scenario}: {size}; progress on stderr", err=True)
            with progress_bar(total_s) as progress:
                res = simulate(scn, dt_s=dt, until_s=until if until is not None else scn.spec.until_s,
                               progress=progress, tables=staging.store(fmt))
            res.summary["wall_s"] = time.perf_counter() - t0
            res.summary["real_time_factor"] = real_time_factor(res.summary)
            from railnet.report.run_figures import draw

            res.write(out, fmt, plot=draw if plot else None, staging=staging)
        finally:
            staging.close()
    except InputError as exc:
        staging.remove_created()  # a run refused before it wrote anything leaves no directory behind
        _fail(exc)
    except OSError as exc:
        typer.echo(f"{out}: cannot write the results: {exc.strerror or exc}", err=True)
        raise typer.Exit(1) from None
    except Interrupted as exc:
        typer.echo(f"interrupted ({exc}): {staging.kept()}; temporary files removed", err=True)
        raise typer.Exit(exc.exit_code) from None
    from railnet.report.balance import print_energy_balance

    print_energy_balance(res.summary, out)
    for w in (res.summary.get("protection") or {}).get("warnings", []):  # railnet.supply: breaker settings
        typer.echo(f"{scn.topology.source}: {w}", err=True)


@app.command()
def validate(files: Annotated[list[Path], typer.Argument(help="input files (kind inferred from content)")]) -> None:
    """Validate input files; exit 0 when all are valid, 2 with `FILE: field.path: message` lines otherwise.

    Example: railnet validate topologies/direttissima.yaml timetables/single/etr1000_validation.yaml
    """
    from railnet.scenario import validate_file

    bad: list[InputError] = []
    shown: set[str] = set()
    for f in files:
        try:
            warnings: list = []
            kind = validate_file(f, warnings)
            _warn(warnings, shown)
            typer.echo(f"{f}: valid {kind}")
        except InputError as exc:
            bad.append(exc)
    if bad:
        exit_with_problems(p for exc in bad for p in exc.problems)  # a shared topology reported once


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
@writes_output_dir("report", param="run_dir", option="RUN_DIR", create=False)
def report(run_dir: Annotated[Path, typer.Argument(help="output directory of `railnet run`")]) -> None:
    """Write report.html into a finished run's directory: energy balance, trains, substations and storage tables,
    speed, time-distance, pantograph voltage/current, voltage envelope, substation power and SOC figures (the
    figures also as report_*.png beside it).

    Example: railnet report out/sim1
    """
    from railnet.report.html import build_report

    try:
        written = build_report(run_dir)  # refuses a directory mixing two runs (railnet.io.rundir)
    except InputError as exc:
        _fail(exc)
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


from railnet.commands.cost import cost as _cost  # noqa: E402

app.command("cost")(_cost)
from railnet.commands.schema import schema as _schema  # noqa: E402

app.command("schema")(_schema)

try:
    from railnet.commands import etcs as _etcs

    app.add_typer(_etcs.app, name="etcs", help="ETCS braking curves (SUBSET-026, RFI A1/A2).")
except ImportError:  # pragma: no cover - the ETCS commands are optional while being developed
    pass


def _untruncated_help(t: typer.Typer) -> None:
    """Give every command and group of ``t`` (recursively) its first help paragraph as short help, so that the
    command lists print it whole (click otherwise cuts it with "..." at the terminal's width)."""
    import inspect

    def first(text: str | None) -> str | None:
        return " ".join(inspect.cleandoc(text).split("\n\n")[0].split()) if text else None

    def given(x: object) -> str | None:  # typer marks an option not given with a DefaultPlaceholder
        return x if isinstance(x, str) else None

    for c in t.registered_commands:
        if c.short_help is None:
            c.short_help = first(c.help or (c.callback.__doc__ if c.callback else None))
    for g in t.registered_groups:
        info = g.typer_instance.info
        if given(g.short_help) is None and given(info.short_help) is None:
            g.short_help = first(given(g.help) or given(info.help) or given(getattr(info.help, "value", None)))
        _untruncated_help(g.typer_instance)


_untruncated_help(app)


def main() -> None:
    """Entry point of the ``railnet`` console script (SIGINT exits 130, SIGTERM 143, temporary files removed)."""
    from railnet.io.signals import Interrupted, install_signal_handlers

    install_signal_handlers()
    try:
        app()
    except (Interrupted, KeyboardInterrupt) as exc:
        code = exc.exit_code if isinstance(exc, Interrupted) else 130
        typer.echo(f"interrupted ({exc or 'SIGINT'}): no partial output files were left in place", err=True)
        sys.exit(code)


if __name__ == "__main__":
    main()

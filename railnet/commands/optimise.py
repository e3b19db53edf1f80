"""``railnet optimise``: optimisation studies with the simulator in the loop (timetable; storage)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from railnet.cliutil import exit_with_problems
from railnet.errors import InputError

app = typer.Typer(help="Optimisation with the simulator in the loop: every evaluation a cached sweep case.",
                  no_args_is_help=True)


@app.command("timetable")
def timetable(
    scenario: Annotated[Path, typer.Argument(help="scenario YAML with a timetable (scheduled services)")],
    out: Annotated[Path, typer.Option("--out", help="output directory")],
    vars_: Annotated[str, typer.Option("--vars", help="decision variables: offsets, dwell, coasting, braking, "
                                                      "style (= coasting,braking), comma separated")] = "offsets",
    bounds: Annotated[list[str] | None, typer.Option(
        "--bounds", help="KIND=LO:HI, repeatable or comma separated; defaults offsets=-120:120 [s], dwell=0:60 "
                         "[s], coasting=0:5 [%], braking=0.4:0.9 [m/s2]")] = None,
    per: Annotated[str, typer.Option(help="one set of variables per service, or per pattern leg")] = "service",
    services: Annotated[str, typer.Option(help="only these services or pattern legs (comma separated)")] = "",
    budget_evals: Annotated[int, typer.Option("--budget-evals", help="simulations at most")] = 40,
    seed: Annotated[int, typer.Option(help="random seed (the search is deterministic for a seed)")] = 1,
    method: Annotated[str, typer.Option(help="pattern (batched compass search from the base) or de (differential "
                                             "evolution)")] = "pattern",
    min_headway_s: Annotated[float | None, typer.Option(
        "--min-headway-s", help="minimum headway [s] (default: from the block layout, else 180 s)")] = None,
    max_delay_s: Annotated[float, typer.Option(
        "--max-delay-s", help="reject a timetable in which a train arrives more than this later than its own new "
                              "timetable (beyond the base run's delay there) [s]")] = 60.0,
    punctuality: Annotated[float, typer.Option(
        "--punctuality-kwh-per-min", help="penalty per minute of lateness against the base timetable [kWh/min]")
    ] = 0.0,
    workers: Annotated[int, typer.Option(help="local worker processes")] = 1,
    scheduler: Annotated[str | None, typer.Option(help="Dask scheduler tcp://HOST:PORT")] = None,
    dask_local: Annotated[bool, typer.Option("--dask-local", help="start a Dask LocalCluster")] = False,
    cache: Annotated[Path | None, typer.Option(help="result cache (default OUT/cache): a rerun resumes")] = None,
) -> None:
    """Departure offsets, dwells and driving style that minimise substation energy net of storage, keeping the
    minimum headways, minimum dwells and the bounds; writes optimised_scenario.yaml (railnet run works on it),
    services.csv, evaluations.csv, pairs_*.csv, report.html with PNGs and summary.json.

    Example: railnet optimise timetable timetables/direttissima_peak.yaml --per pattern --vars offsets,style
    --budget-evals 24 --workers 2 --out out/opt_peak
    """
    import math

    from railnet.optimise.timetable import Settings, optimise_timetable
    from railnet.optimise.timetable_output import write_all
    from railnet.optimise.timetable_search import RunOptions
    from railnet.optimise.timetable_vars import parse_bounds, parse_vars
    from railnet.sweep import SweepError

    try:
        if out.exists() and not out.is_dir():
            raise InputError.single("--out", "", f"must be a directory, {out} is a file")
        if workers < 1:
            raise InputError.single("--workers", "", f"must be at least 1, got {workers}")
        if min_headway_s is not None and not math.isfinite(min_headway_s):
            raise InputError.single("--min-headway-s", "", f"must be finite, got {min_headway_s}")
        st = Settings(kinds=parse_vars(vars_), bounds=parse_bounds(bounds or []), per=per,
                      budget_evals=budget_evals, seed=seed, method=method, weight_kwh_per_min=punctuality,
                      min_headway_s=min_headway_s, max_delay_s=max_delay_s,
                      services=tuple(x.strip() for x in services.split(",") if x.strip()),
                      options=RunOptions(workers=workers, scheduler=scheduler, dask_local=dask_local,
                                         cache_dir=str(cache if cache is not None else out / "cache"),
                                         progress=True))
        outcome = optimise_timetable(scenario, st)
        summ = write_all(outcome, out)
    except InputError as exc:
        exit_with_problems(exc.problems)
    except SweepError as exc:
        typer.echo(f"railnet optimise timetable: {exc}", err=True)
        raise typer.Exit(2) from None
    s, pc, e = summ["saving"], summ["punctuality_cost"], summ["evaluations"]
    typer.echo(f"saving {s['substations_net_kwh']:,.1f} kWh ({s['substations_net_pct'] or 0:.2f} %) of substation "
               f"energy net of storage; punctuality cost {pc['lateness_vs_base_min']:,.1f} min against the base "
               f"timetable; {e['simulated']} simulations in {e['search_wall_s']:,.1f} s; results in {out}")

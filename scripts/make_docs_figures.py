"""The numbers the docs quote from runs, computed: ``python scripts/make_docs_figures.py [--write] [GROUP ...]``
(from the repository root; default: every group).

Each quoted number sits in docs/*.md or README.md between markers ``<!--fig:KEY-->...<!--/fig-->`` (invisible
when the Markdown is rendered). A group runs what its numbers come from and returns ``{KEY: text}``; the script
prints them and, with ``--write``, puts them into the docs. tests/report/test_docs_figures.py checks that the docs
hold what the groups compute: the cheap groups in every test run, ``thesis_storage`` (about 70 simulations of the
thesis scenario) marked slow. Timings are not figures of this kind: they depend on the machine.
"""

from __future__ import annotations

import re
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MARK = re.compile(r"<!--fig:([A-Za-z0-9_.-]+)-->(.*?)<!--/fig-->", re.S)
DOCS = ("README.md", "docs")


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_")


def _kwh(x: float) -> str:
    return f"{x:,.1f}"


def netrun(tmp: Path) -> dict[str, str]:
    """The two-train battery run of tests/report (docs/outputs.md, net of storage)."""
    sys.path.insert(0, str(ROOT / "tests"))
    from report.netrun import net_scenario

    import railnet

    s = railnet.simulate(railnet.load_scenario(net_scenario(tmp))).summary
    return {"outputs.netrun.substations": _kwh(s["energy_kwh"]["substations"]),
            "outputs.netrun.emptier": _kwh(-s["energy_kwh_net"]["storage_stored_change"]),
            "outputs.netrun.net": _kwh(s["energy_kwh_net"]["substations_net"])}


def tiny_saving(tmp: Path) -> dict[str, str]:
    """The 392 kWh battery at SB of the tiny line (docs/cost.md, --baseline): the optimiser's saving per run."""
    sys.path.insert(0, str(ROOT / "tests"))
    from tiny_line import scenario

    import railnet
    from railnet.optimise.storage import PlacementProblem, optimise
    from railnet.optimise.storage_model import parse_sites, parse_sizes
    from railnet.optimise.storage_value import Economics

    path = scenario(tmp)
    topo = railnet.load_scenario(path).topology
    prob = PlacementProblem(path, parse_sites("SB", topo), parse_sizes(["battery=392"], ["battery"]), 3e5,
                            Economics(runs_per_day=15))
    out = optimise(prob, method="exhaustive", workers=1, cache_dir=None, progress=False)
    return {"cost.tiny.saving": f"{out.best['saving_kwh_per_run']:.1f}"}


def thesis_storage(tmp: Path) -> dict[str, str]:
    """``railnet optimise storage`` on the thesis scenario as docs/optimise.md runs it (SSE04-SSE08, every kind at
    the default sizes, 1.5 MEUR, 15 runs a day), and the thesis's three 784 kWh batteries (SSE05-SSE07)."""
    import railnet
    from railnet.optimise.storage import PlacementProblem, optimise
    from railnet.optimise.storage_model import parse_sites, parse_sizes
    from railnet.optimise.storage_value import Economics

    path = str(ROOT / "timetables" / "thesis" / "etr1000_oneway_sim1.yaml")
    topo = railnet.load_scenario(path).topology
    kinds = ["battery", "supercap", "reversible"]
    prob = PlacementProblem(path, parse_sites("SSE04,SSE05,SSE06,SSE07,SSE08", topo), parse_sizes([], kinds),
                            1.5e6, Economics(runs_per_day=15))
    out = optimise(prob, method="auto", workers=1, cache_dir=tmp / "cache", progress=False)
    base = out.base["run"]
    f = {"opt.base_net": _kwh(base["substations_net_kwh"]), "opt.simulated": str(len(out.evaluated)),
         "opt.best_npv": f"{out.best['npv_eur'] / 1e3:,.1f}"}
    for r in out.evaluated:
        if len(r["config"]) == 1:
            (s, o), = r["config"]
            site, opt = prob.sites[s].label, prob.options[o]
            f[f"opt.single.{site}.{_slug(opt.label)}"] = f"{r['saving_kwh_per_run']:.1f}"
    devices = [r for r in out.evaluated if r["config"]]
    top = max(devices, key=lambda r: r["npv_eur"])
    f["opt.best_device_npv"] = f"{top['npv_eur'] / 1e3:,.1f}"
    f["opt.best_device"] = top["label"]
    f["opt.nonconverged_configs"] = str(sum(1 for r in out.evaluated if r["run"]["non_converged_steps"]))
    for r in out.marginal:
        f[f"opt.greedy.{r['step']}.site"] = r["site"]
        f[f"opt.greedy.{r['step']}.saving"] = f"{r['marginal_saving_kwh_per_run']:+.1f}"
    three = PlacementProblem(path, parse_sites("SSE05,SSE06,SSE07", topo), parse_sizes(["battery=784.4/12"],
                             ["battery"]), 1e9, Economics(runs_per_day=15))
    o3 = optimise(three, method="milp", workers=1, cache_dir=tmp / "cache3", progress=False)
    for r in o3.marginal:
        f[f"opt.three.{r['step']}.site"] = r["site"]
        f[f"opt.three.{r['step']}.saving"] = f"{r['marginal_saving_kwh_per_run']:+.1f}"
    return f


def readme_sites(tmp: Path) -> dict[str, str]:
    """README "Which battery site?": the thesis scenario's battery moved to each of SSE05-SSE07 (and none), the
    substations' energy net of storage; docs/outputs.md's raw and net drops at SSE05 and SSE06."""
    import yaml

    import railnet

    doc = yaml.safe_load((ROOT / "timetables" / "thesis" / "etr1000_oneway_sim1.yaml").read_text(encoding="utf-8"))
    e = {}
    for site in ("none", "SSE05", "SSE06", "SSE07"):
        s = dict(doc)
        s["storage"] = [] if site == "none" else [{**doc["storage"][0], "id": f"B_{site}", "substation": site}]
        s["replace_storage"] = True
        p = tmp / f"site_{site}.yaml"  # the scenario names bundled files (direttissima, etr1000)
        p.write_text(yaml.safe_dump(s, sort_keys=False), encoding="utf-8")
        e[site] = railnet.simulate(railnet.load_scenario(p)).summary
    net = {k: v["energy_kwh_net"]["substations_net"] for k, v in e.items()}
    raw = {k: v["energy_kwh"]["substations"] for k, v in e.items()}
    f = {f"readme.sites.{k}": _kwh(v) for k, v in net.items()}
    best = min(("SSE05", "SSE06", "SSE07"), key=lambda k: net[k])
    f["readme.sites.best"] = best
    f["readme.sites.best_saving"] = _kwh(net["none"] - net[best])
    f["readme.sites.SSE05.raw"] = _kwh(raw["SSE05"])
    f["readme.sites.SSE05.emptier"] = _kwh(-e["SSE05"]["energy_kwh_net"]["storage_stored_change"])
    for k in ("SSE05", "SSE06"):
        f[f"outputs.thesis.{k}.substations_drop"] = _kwh(raw["none"] - raw[k])
        f[f"outputs.thesis.{k}.net_drop"] = _kwh(net["none"] - net[k])
    return f


GROUPS: dict[str, Callable[[Path], dict[str, str]]] = {"netrun": netrun, "tiny_saving": tiny_saving,
                                                       "readme_sites": readme_sites, "thesis_storage": thesis_storage}
#: the group computing each key, by the key's prefix
PREFIXES = {"outputs.netrun.": "netrun", "cost.tiny.": "tiny_saving", "opt.": "thesis_storage",
            "readme.sites.": "readme_sites", "outputs.thesis.": "readme_sites"}


def group_of(key: str) -> str | None:
    return next((g for pre, g in PREFIXES.items() if key.startswith(pre)), None)


def doc_files(root: Path = ROOT) -> list[Path]:
    """README.md and every docs/*.md."""
    return [root / "README.md", *sorted((root / "docs").glob("*.md"))]


def quoted(root: Path = ROOT) -> dict[str, list[tuple[Path, str]]]:
    """Every marked number in the docs: KEY -> [(file, the text between the markers)]."""
    out: dict[str, list[tuple[Path, str]]] = {}
    for p in doc_files(root):
        for m in MARK.finditer(p.read_text(encoding="utf-8")):
            out.setdefault(m.group(1), []).append((p, m.group(2)))
    return out


def compute(groups: list[str]) -> dict[str, str]:
    values: dict[str, str] = {}
    for g in groups:
        with tempfile.TemporaryDirectory(prefix=f"railnet-docs-{g}-") as tmp:
            values.update(GROUPS[g](Path(tmp)))
    return values


def write(values: dict[str, str], root: Path = ROOT) -> list[Path]:
    """Put ``values`` between their markers in the docs; returns the files changed."""
    changed = []
    for p in doc_files(root):
        text = p.read_text(encoding="utf-8")
        new = MARK.sub(lambda m: f"<!--fig:{m.group(1)}-->{values.get(m.group(1), m.group(2))}<!--/fig-->", text)
        if new != text:
            p.write_text(new, encoding="utf-8")
            changed.append(p)
    return changed


def main(argv: list[str]) -> int:
    groups = [a for a in argv if not a.startswith("--")] or list(GROUPS)
    unknown = [g for g in groups if g not in GROUPS]
    if unknown:
        print(f"unknown group(s) {unknown}; groups: {', '.join(GROUPS)}", file=sys.stderr)
        return 2
    values = compute(groups)
    docs = quoted()
    for k in sorted(values):
        where = ", ".join(f"{p.relative_to(ROOT)} {t!r}" for p, t in docs.get(k, [])) or "not quoted"
        print(f"{k} = {values[k]}   ({where})")
    if "--write" in argv:
        for p in write(values):
            print(f"updated {p.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""The README's numbers: one generated file, ``docs/numbers.json``, and the text written from it.

Three generators record their figures, each in its own section of ``docs/numbers.json``:

- ``validation``: ``make validation`` (:func:`caudal.pages.validation.write_page`);
- ``study``: ``caudal reproduce`` writes ``numbers.json`` into its folder
  (:func:`caudal.paper.headline.study_numbers`), copied here by ``make numbers``;
- ``bench``: ``caudal bench --json FILE``, the figures of :func:`bench_figures` copied here by
  ``make numbers``.

The "Numbers" section of README.md, between :data:`BEGIN` and :data:`END`, is
:func:`readme_section` of that file, and the headline table of docs/performance.md (between
:data:`PERF_BEGIN` and :data:`PERF_END`) is :func:`performance_section` (``python -m
caudal.pages.numbers`` writes both); a test asserts they are, so no number there is typed by hand.

Usage: ``python -m caudal.pages.numbers [--study FOLDER/numbers.json] [--bench bench.json]
[--numbers docs/numbers.json] [--readme README.md]``.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

BEGIN = ("<!-- numbers: begin (written by python -m caudal.pages.numbers from docs/numbers.json) "
         "-->")
END = "<!-- numbers: end -->"
PERF_BEGIN = ("<!-- bench: begin (written by python -m caudal.pages.numbers from "
              "docs/numbers.json) -->")
PERF_END = "<!-- bench: end -->"
NUMBERS = Path(__file__).resolve().parents[2] / "docs" / "numbers.json"
COMMANDS = {"validation": "make validation", "study": "make reproduce && make numbers",
            "bench": "make bench && make numbers"}


def load(path: str | Path = NUMBERS) -> dict[str, Any]:
    """The sections of ``numbers.json`` (empty if it does not exist)."""
    p = Path(path)
    return json.loads(p.read_text()) if p.exists() else {}


def record(section: str, values: Mapping[str, Any], path: str | Path = NUMBERS) -> None:
    """Replace one section of ``numbers.json`` by ``values`` (written atomically)."""
    from caudal.files import atomic_write_text

    if section not in COMMANDS:
        raise ValueError(f"unknown section {section!r}; one of {', '.join(COMMANDS)}")
    data = load(path)
    data[section] = {"command": COMMANDS[section], "values": dict(values)}
    atomic_write_text(path, json.dumps(data, indent=1, sort_keys=True) + "\n")


def bench_figures(bench: Mapping[str, Any]) -> dict[str, Any]:
    """The figures of a ``caudal bench --json`` file that the README quotes."""
    m = bench["machine"]
    large = bench.get("large_wake", {})
    keys = ("pair_rate", "pair_rate_numpy", "pair_rate_ratio", "cycle_time_ratio",
            "cycle_time_ratio_off", "management_error_C_T", "management_error_C_P",
            "management_error_20_C_T", "management_error_20_C_P", "case_seconds",
            "run_seconds", "design_seconds", "design_seconds_mechanical", "coupled_cost_ratio",
            "options_cost_ratio", "finite_span_cost_ratio", "reproduce_seconds",
            "python_case_seconds", "kernel_seconds", "case_kernel_ratio",
            "sweep_cases_per_second", "vortex_lattice_cost_ratio", "optimise_seconds",
            "free_swimming_ratio")
    out: dict[str, Any] = {k: bench.get(k) for k in keys}
    out.update(nproc=m["nproc"], cpu=m["cpu"], python=m["python"], numpy=m["numpy"],
               numba=m["numba"], load_average=m.get("load_average_1min"),
               large_wake_n=bench.get("large_wake_n"),
               wake_sums_seconds=bench.get("wake_sums_seconds"),
               wake_sums_seconds_threads=bench.get("wake_sums_seconds_threads"))
    for name in ("wake", "cloud"):
        out[f"tree_{name}_speedup"] = large.get(name, {}).get("speedup")
        out[f"tree_{name}_error"] = large.get(name, {}).get("max_rel_error")
    return out


def _pct(x: float, digits: int = 1) -> str:
    return f"{100 * x:.{digits}f} %"


def _g(x: float | None, fmt: str = ".2g") -> str:
    """``x`` formatted, exponents written short (3.9e9, 9.8e-5); "-" when not measured."""
    if x is None:
        return "-"
    text = format(x, fmt)
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def _experiment(v: Mapping[str, Any]) -> str:
    """Inviscid and best-option RMS errors against Anderson's measurements, per quantity."""
    inviscid = ", ".join(f"{q} {_pct(v[f'experiment_{q}_inviscid'], 0)}" for q in _QUANTITIES)
    best = ", ".join(f"{q} {_pct(v[f'experiment_{q}_best'], 0)} "
                     f"({v[f'experiment_{q}_best_label']})" for q in _QUANTITIES)
    return f"inviscid {inviscid}; the best of caudal's options per quantity {best}"


_QUANTITIES = ("C_T", "C_P", "efficiency")


def _validation(v: Mapping[str, Any]) -> list[str]:
    return [
        "**Validation** (`make validation` writes [docs/validation.md](docs/validation.md); the "
        f"tests assert the same functions): steady lift of the 12 % profile within "
        f"{_g(100 * v['steady_lift_error'], '.1g')} % of the exact conformal value; Wagner's "
        f"function within {v['wagner_max']:.3f} for s = 2 ... 20; Garrick's thrust within "
        f"{_pct(v['garrick_sway_thrust'])} and efficiency within "
        f"{_pct(v['garrick_sway_efficiency'])} for pure sway at k = 0.25 ... 2, and within "
        f"{_pct(v['garrick_yaw_thrust'])} (thrust) for sway with yaw about c/3; impulse and "
        f"surface-pressure routes within {_pct(v['route_x'])} (X) and {_pct(v['route_y'])} (Y) "
        "RMS of the amplitude; halving the step changes C_T by "
        f"{_pct(v['step_change_C_T'], 2)} and C_P by {_pct(v['step_change_C_P'], 2)}. Against "
        "Anderson et al.'s (1998) measurements over St_TE 0.15-0.45, RMS relative error on the "
        f"paper's kinematics: {_experiment(v)} (docs/validation.md, section 7, has both "
        "kinematics and every option)."]


def _study(s: Mapping[str, Any]) -> list[str]:
    return [
        "**The paper's study** (`make reproduce`, `results/paper/report.md`): thrust grows and "
        "efficiency falls with St_TE (agrees); the efficiency peaks at St_TE = "
        f"{s['eta_peak_st_te']:.2f} in inviscid flow, below the paper's 0.25-0.4 (partly); no "
        "positive constant lateral compliance exists anywhere in 0.1-0.5, because the water "
        "resists the sway with a stiffness several times the foil's m w^2, and the lateral drive "
        f"has almost no negative work to recover ({100 * s['lateral_savable_min']:.1f}-"
        f"{_pct(s['lateral_savable_max'])} savable); with the tuner's work counted the paper's "
        f"law costs energy ({-100 * s['law_combined_max']:.0f}-"
        f"{_pct(-s['law_combined_min'], 0)} more on both joints together) instead of saving "
        f"5-10 %. Springs pay off for a foil {s['mass_factor_min']:g}-{s['mass_factor_max']:g} "
        "times heavier per unit span (`fig_readings.png`). What does save energy (section of "
        "the report, `fig_savings.png`): with ordinary springs, series or parallel, constant or "
        f"scheduled, at most {_pct(s['sway_battery_ordinary'])} of the sway drive's battery "
        f"energy and {_pct(s['yaw_battery_ordinary'])} of the yaw drive's (example motors, "
        "St_TE 0.1-0.5); a parallel spring cancels the water's stiffness-like load only as a "
        f"negative-stiffness element, which saves up to {_pct(s['sway_battery_negative'], 0)} "
        f"(sway) and {_pct(s['yaw_battery_negative'], 0)} (yaw)."]


def _bench_rows(b: Mapping[str, Any]) -> list[tuple[str, str, str]]:
    return [
        ("compiled vortex-vortex kernel, one core, N = 2000 (`pair_rate`)",
         f"{_g(b['pair_rate'])} interactions/s", ">= 0.5e9"),
        (f"against the numpy reference in the same run (`pair_rate_numpy`: "
         f"{_g(b['pair_rate_numpy'])}/s)", f"{_g(b['pair_rate_ratio'], '.0f')}x", ">= 20x"),
        ("20 cycles / 10 cycles of the default case, wake management on (`cycle_time_ratio`)",
         f"{_g(b['cycle_time_ratio'], '.3g')} (off: {_g(b['cycle_time_ratio_off'], '.3g')})",
         "<= 2.2"),
        ("change of C_T, C_P caused by the management, default case (`management_error`)",
         f"{_g(b['management_error_C_T'], '.1e')}, {_g(b['management_error_C_P'], '.1e')} "
         f"(after 20 cycles: {_g(b['management_error_20_C_T'], '.1e')}, "
         f"{_g(b['management_error_20_C_P'], '.1e')})", "< 0.5 %"),
        ("the default case: the compiled march stopped once periodic, the run checks, both "
         "joints' spring designs (`case_seconds`; the Python march it replaced, same run: "
         f"{_g(b.get('python_case_seconds'), '.3g')} s)", f"{_g(b['case_seconds'], '.3g')} s",
         "<= 0.15 s"),
        ("the same case over its wake sums alone (`case_kernel_ratio`; `kernel_seconds` "
         f"{_g(b.get('kernel_seconds'), '.2g')} s)", _g(b.get("case_kernel_ratio"), ".3g"),
         "<= 3"),
        ("`caudal run` of the default case, end to end, warm cache (`run_seconds`)",
         f"{_g(b['run_seconds'], '.3g')} s", "<= 1.5 s"),
        ("a map of default cases through the sweep store, 2 workers "
         "(`sweep_cases_per_second`)", _g(b.get("sweep_cases_per_second"), ".3g"), ">= 6"),
        ("one joint's drive design, every scheme priced with the example motor "
         "(`design_seconds`)", f"{_g(1e3 * b['design_seconds'])} ms "
         f"({_g(1e3 * b['design_seconds_mechanical'])} ms without a motor)", "< 50 ms"),
        ("both joints free (coupled foil-spring-water) against prescribed, same steps "
         "(`coupled_cost_ratio`)", _g(b["coupled_cost_ratio"], ".3g"), "<= 1.5"),
        ("default case with profile drag and leading-edge shedding against neither "
         "(`options_cost_ratio`)", _g(b.get("options_cost_ratio"), ".3g"), "<= 2"),
        ("default case as a fin of span 0.15 m (lifting line, 4 strips) against the 2-D "
         "section (`finite_span_cost_ratio`)", _g(b.get("finite_span_cost_ratio"), ".3g"),
         "<= 4"),
        ("the same fin on the vortex lattice (12 x 12 panels) against the 2-D section "
         "(`vortex_lattice_cost_ratio`)", _g(b.get("vortex_lattice_cost_ratio"), ".3g"), ""),
        ("the example free-swimming robot against the same robot clamped "
         "(`free_swimming_ratio`)", _g(b.get("free_swimming_ratio"), ".3g"), "<= 3"),
        ("`caudal reproduce`, the whole study on both cores (`reproduce_seconds`)",
         f"{_g(b['reproduce_seconds'], '.3g')} s", "<= 20 s"),
        ("`caudal design examples/design_robot.toml` (`optimise_seconds`)",
         f"{_g(b.get('optimise_seconds'), '.3g')} s", "<= 45 s"),
        (f"tree code against the direct sum at N = {b['large_wake_n']}: speed-up, max. "
         "relative error", f"{_g(b['tree_wake_speedup'])}x, {_g(b['tree_wake_error'], '.1g')} "
         f"(dense random cloud: {_g(b['tree_cloud_speedup'])}x, "
         f"{_g(b['tree_cloud_error'], '.1g')})", ">= 5x, < 1e-6"),
    ]


def _bench(b: Mapping[str, Any]) -> list[str]:
    rows = _bench_rows(b)
    return [
        "**Speed** (`make bench`, a benchmark and not a test; details and a profile in "
        f"[docs/performance.md](docs/performance.md)). Measured on a {b['nproc']}-core machine "
        f"(\"{b['cpu']}\", shared with other work), Python {b['python']}, numpy {b['numpy']}, "
        f"numba {b['numba']}:", "", "| figure | measured | required |", "|---|---|---|",
        *(f"| {a} | {m} | {r} |" for a, m, r in rows)]


def readme_section(numbers: Mapping[str, Any]) -> str:
    """The README's "Numbers" text (between the markers) from the sections of numbers.json."""
    parts = ["Every number here is written from [docs/numbers.json](docs/numbers.json), which "
             "the commands named below generate (`python -m caudal.pages.numbers`)."]
    for name, render in (("validation", _validation), ("study", _study), ("bench", _bench)):
        if name in numbers:
            parts.append("\n".join(render(numbers[name]["values"])))
    return "\n\n".join(parts) + "\n"


def performance_section(numbers: Mapping[str, Any]) -> str:
    """The headline table of docs/performance.md from the bench section of numbers.json."""
    b = numbers["bench"]["values"]
    sums = f"{_g(1e3 * b['wake_sums_seconds'], '.3g')} ms" if b["wake_sums_seconds"] else "-"
    if b.get("wake_sums_seconds_threads"):
        sums += f" / {_g(1e3 * b['wake_sums_seconds_threads'], '.3g')} ms"
    load_average = b.get("load_average")
    rows = [*_bench_rows(b), ("all wake sums (pairs + images) at N = 2000, one core / two "
                              "threads", sums, "")]
    return "\n".join([
        f"Measured by `make bench` (`caudal bench --json results/bench.json`): `nproc` = "
        f"{b['nproc']}, CPU \"{b['cpu']}\", Python {b['python']}, numpy {b['numpy']}, numba "
        f"{b['numba']}, load average {_g(load_average, '.2g')} when the run started (the "
        "machine is shared). Every figure is compared with a baseline timed in the same run.",
        "", "| figure | measured | required |", "|---|---|---|",
        *(f"| {a} | {m} | {r} |" for a, m, r in rows)]) + "\n"


def write_readme(readme: str | Path, numbers: str | Path = NUMBERS) -> bool:
    """Rewrite the README's "Numbers" section and the headline table of docs/performance.md
    beside ``numbers``; True if either changed."""
    from caudal.pages.markers import write_between_markers

    data = load(numbers)
    changed = write_between_markers(readme, BEGIN, END, readme_section(data))
    page = Path(numbers).parent / "performance.md"
    if "bench" in data and page.exists():
        changed |= write_between_markers(page, PERF_BEGIN, PERF_END, performance_section(data))
    return changed


def main(argv: list[str] | None = None) -> None:
    """Copy the study's and the benchmark's figures into numbers.json; rewrite the README."""
    ap = argparse.ArgumentParser(prog="python -m caudal.pages.numbers", description=__doc__)
    ap.add_argument("--study", type=Path, help="numbers.json written by caudal reproduce")
    ap.add_argument("--bench", type=Path, help="JSON written by caudal bench --json")
    ap.add_argument("--numbers", type=Path, default=NUMBERS)
    ap.add_argument("--readme", type=Path, default=NUMBERS.parent.parent / "README.md")
    args = ap.parse_args(argv)
    for section, path in (("study", args.study), ("bench", args.bench)):
        if path is None:
            continue
        if not path.exists():
            print(f"{path} not found: the {section} section is kept as it is")
            continue
        data = json.loads(path.read_text())
        record(section, data["values"] if section == "study" else bench_figures(data),
               args.numbers)
    write_readme(args.readme, args.numbers)


if __name__ == "__main__":  # pragma: no cover
    main()
